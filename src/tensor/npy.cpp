#include "tensor/npy.hpp"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <regex>

#include "tensor/atomic_file.hpp"

DG_NAMESPACE_BEGIN

NpyArray read_npy(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  DG_CHECK(in, "cannot open ", path);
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
