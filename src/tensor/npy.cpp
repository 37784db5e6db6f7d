#include "tensor/npy.hpp"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <regex>
#include <sstream>

#include <zip.h>

#include "tensor/atomic_file.hpp"

DG_NAMESPACE_BEGIN

namespace {
// One .npy stream (a file, or an .npz member); `path` names it in errors.
NpyArray parse_npy(std::istream& in, const std::string& path) {
  char magic[8];
  in.read(magic, 8);
  DG_CHECK(in && std::memcmp(magic, "\x93NUMPY", 6) == 0, path, " is not a .npy file");
  const int major = static_cast<unsigned char>(magic[6]);
  uint32_t header_len = 0;
  if (major == 1) {
    unsigned char b[2];
    in.read(reinterpret_cast<char*>(b), 2);
    header_len = b[0] | (b[1] << 8);
  } else {
    DG_CHECK(major == 2 || major == 3, path, ": unsupported .npy version ", major);
    unsigned char b[4];
    in.read(reinterpret_cast<char*>(b), 4);
    header_len = b[0] | (b[1] << 8) | (b[2] << 16) | (static_cast<uint32_t>(b[3]) << 24);
  }
  std::string header(header_len, '\0');
  in.read(header.data(), header_len);
  DG_CHECK(in, path, ": truncated .npy header");

  std::smatch m;
  DG_CHECK(std::regex_search(header, m, std::regex("'descr'\\s*:\\s*'([^']*)'")), path, ": no dtype in header");
  const std::string descr = m[1];
  DG_CHECK(descr == "<f4" || descr == "<f8", path, ": dtype ", descr, " is not supported (need float32 or float64)");
  DG_CHECK(std::regex_search(header, m, std::regex("'fortran_order'\\s*:\\s*(True|False)")), path,
           ": no fortran_order in header");
  DG_CHECK(m[1] == "False", path, ": Fortran-ordered arrays are not supported (save with np.ascontiguousarray)");
  DG_CHECK(std::regex_search(header, m, std::regex("'shape'\\s*:\\s*\\(([^)]*)\\)")), path, ": no shape in header");
  std::vector<int64_t> dims;
  const std::string shape_text = m[1];
  std::regex num("\\d+");
  for (auto it = std::sregex_iterator(shape_text.begin(), shape_text.end(), num); it != std::sregex_iterator(); ++it)
    dims.push_back(std::stoll(it->str()));

  NpyArray a{Shape(dims), {}};
  const int64_t n = a.shape.numel();
  a.values.resize(n);
  if (descr == "<f4") {
    std::vector<float> buf(n);
    in.read(reinterpret_cast<char*>(buf.data()), n * 4);
    DG_CHECK(in.gcount() == n * 4, path, ": truncated data (expected ", n, " float32 values for shape ",
             a.shape.str(), ")");
    for (int64_t i = 0; i < n; ++i) a.values[i] = buf[i];
  } else {
    in.read(reinterpret_cast<char*>(a.values.data()), n * 8);
    DG_CHECK(in.gcount() == n * 8, path, ": truncated data (expected ", n, " float64 values for shape ",
             a.shape.str(), ")");
  }
  return a;
}
}  // namespace

NpyArray read_npy(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  DG_CHECK(in, "cannot open ", path);
  return parse_npy(in, path);
}

std::vector<std::pair<std::string, NpyArray>> read_npz(const std::string& path) {
  int err = 0;
  zip_t* z = zip_open(path.c_str(), ZIP_RDONLY, &err);
  DG_CHECK(z, path, ": cannot open as an .npz (zip) archive");
  struct Close {
    zip_t* z;
    ~Close() { zip_discard(z); }
  } close{z};
  std::vector<std::pair<std::string, NpyArray>> out;
  const zip_int64_t n = zip_get_num_entries(z, 0);
  for (zip_int64_t i = 0; i < n; ++i) {
    zip_stat_t st;
    DG_CHECK(zip_stat_index(z, i, 0, &st) == 0 && (st.valid & ZIP_STAT_SIZE) && (st.valid & ZIP_STAT_NAME), path,
             ": cannot read member ", i);
    const std::string name = st.name;
    DG_CHECK(st.size < (uint64_t(1) << 34), path, ": member ", name, " is too large");
    std::string bytes(st.size, '\0');
    zip_file_t* zf = zip_fopen_index(z, i, 0);
    DG_CHECK(zf, path, ": cannot open member ", name);
    const zip_int64_t got = zip_fread(zf, bytes.data(), st.size);
    zip_fclose(zf);
    DG_CHECK(got == static_cast<zip_int64_t>(st.size), path, ": member ", name, " is truncated or corrupt");
    std::istringstream in(bytes);
    const std::string key = name.size() > 4 && name.ends_with(".npy") ? name.substr(0, name.size() - 4) : name;
    out.emplace_back(key, parse_npy(in, path + ":" + name));
  }
  return out;
}

Tensor read_npy_tensor(const std::string& path) {
  NpyArray a = read_npy(path);
  Tensor t = Tensor::empty(a.shape, path);
  for (int64_t i = 0; i < t.numel(); ++i) t[i] = static_cast<real>(a.values[i]);
  return t;
}

void write_npy(const std::string& path, const Shape& shape, const std::vector<double>& values, bool as_f64) {
  DG_CHECK(static_cast<int64_t>(values.size()) == shape.numel(), "write_npy ", path, ": ", values.size(),
           " values for shape ", shape.str());
  std::string dims;
  for (int i = 0; i < shape.ndim(); ++i) dims += std::to_string(shape.dims()[i]) + (shape.ndim() == 1 ? "," : i + 1 < shape.ndim() ? ", " : "");
  std::string header = std::string("{'descr': '") + (as_f64 ? "<f8" : "<f4") + "', 'fortran_order': False, 'shape': (" +
                       dims + "), }";
  const size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header.push_back('\n');
  write_atomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    DG_CHECK(out, "cannot write ", tmp);
    out.write("\x93NUMPY\x01\x00", 8);
    const uint16_t len = static_cast<uint16_t>(header.size());
    const unsigned char lb[2] = {static_cast<unsigned char>(len & 0xff), static_cast<unsigned char>(len >> 8)};
    out.write(reinterpret_cast<const char*>(lb), 2);
    out.write(header.data(), header.size());
    if (as_f64) {
      out.write(reinterpret_cast<const char*>(values.data()), values.size() * 8);
    } else {
      std::vector<float> f(values.begin(), values.end());
      out.write(reinterpret_cast<const char*>(f.data()), f.size() * 4);
    }
    DG_CHECK(out.good(), "write failed: ", tmp);
  });
}

void write_npy(const std::string& path, const Tensor& t) {
  write_npy(path, t.shape(), std::vector<double>(t.data(), t.data() + t.numel()), false);
}

DG_NAMESPACE_END
