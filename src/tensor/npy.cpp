#include "tensor/npy.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <zip.h>

#include "tensor/atomic_file.hpp"
#include "tensor/memory_limit.hpp"

DG_NAMESPACE_BEGIN

namespace {

// Real headers are a few hundred bytes; a corrupt length must not make us allocate gigabytes.
constexpr uint32_t kMaxHeaderBytes = 1u << 16;

// The shape tuple's text "3, 4" / "5," / "" -> dims; every entry a non-negative integer.
std::vector<int64_t> parse_shape(const std::string& text, const std::string& path) {
  std::vector<int64_t> dims;
  size_t pos = 0;
  while (pos <= text.size()) {
    const size_t comma = std::min(text.find(',', pos), text.size());
    std::string item = text.substr(pos, comma - pos);
    item.erase(0, item.find_first_not_of(" \t"));
    item.erase(item.find_last_not_of(" \t") + 1);
    if (item.empty()) {
      // "(5,)" ends in a comma; "()" is a scalar. An empty entry elsewhere is malformed.
      DG_CHECK(comma >= text.size() || text.find_first_not_of(" \t", comma + 1) == std::string::npos, path,
               ": bad shape (", text, ") in the .npy header");
      break;
    }
    int64_t d = -1;
    const auto [ptr, ec] = std::from_chars(item.data(), item.data() + item.size(), d);
    DG_CHECK(ec != std::errc::result_out_of_range, path, ": shape entry ", item, " in the .npy header is too large");
    DG_CHECK(ec == std::errc() && ptr == item.data() + item.size() && d >= 0, path, ": shape entry '", item,
             "' in the .npy header is not a non-negative integer");
    dims.push_back(d);
    DG_CHECK(dims.size() <= 32, path, ": the .npy header has more than 32 dimensions");
    pos = comma + 1;
  }
  return dims;
}

// The value of 'key' in the header's dict: a quoted string's contents, a tuple's contents
// (without the parentheses), or a bare word (True/False). A plain scan, not std::regex, whose
// recursion a long header can overflow.
std::string header_value(const std::string& header, const std::string& key, const std::string& path) {
  const std::string quoted = "'" + key + "'";
  size_t p = header.find(quoted);
  DG_CHECK(p != std::string::npos, path, ": no '", key, "' in the .npy header");
  p += quoted.size();
  const auto skip_space = [&] {
    while (p < header.size() && (header[p] == ' ' || header[p] == '\t')) ++p;
  };
  skip_space();
  DG_CHECK(p < header.size() && header[p] == ':', path, ": no value for '", key, "' in the .npy header");
  ++p;
  skip_space();
  DG_CHECK(p < header.size(), path, ": no value for '", key, "' in the .npy header");
  const char open = header[p];
  if (open == '\'' || open == '"' || open == '(') {
    const char close = open == '(' ? ')' : open;
    const size_t e = header.find(close, p + 1);
    DG_CHECK(e != std::string::npos, path, ": unterminated value for '", key, "' in the .npy header");
    return header.substr(p + 1, e - p - 1);
  }
  size_t e = p;
  while (e < header.size() && std::isalnum(static_cast<unsigned char>(header[e]))) ++e;
  return header.substr(p, e - p);
}

// One .npy stream of `size` bytes (a file, or an .npz member); `path` names it in errors.
NpyArray parse_npy(std::istream& in, uint64_t file_size, const std::string& path) {
  char magic[8];
  in.read(magic, 8);
  DG_CHECK(in && std::memcmp(magic, "\x93NUMPY", 6) == 0, path, " is not a .npy file");
  const int major = static_cast<unsigned char>(magic[6]);
  uint32_t header_len = 0;
  uint64_t preamble = 0;
  if (major == 1) {
    unsigned char b[2];
    in.read(reinterpret_cast<char*>(b), 2);
    header_len = b[0] | (b[1] << 8);
    preamble = 10;
  } else {
    DG_CHECK(major == 2 || major == 3, path, ": unsupported .npy version ", major);
    unsigned char b[4];
    in.read(reinterpret_cast<char*>(b), 4);
    header_len = b[0] | (b[1] << 8) | (b[2] << 16) | (static_cast<uint32_t>(b[3]) << 24);
    preamble = 12;
  }
  DG_CHECK(in, path, ": truncated .npy header");
  DG_CHECK(header_len <= kMaxHeaderBytes && preamble + header_len <= file_size, path, ": the .npy header claims ",
           header_len, " bytes but the file has ", file_size, " (corrupt file?)");
  std::string header(header_len, '\0');
  in.read(header.data(), header_len);
  DG_CHECK(in, path, ": truncated .npy header");

  const std::string descr = header_value(header, "descr", path);
  DG_CHECK(descr == "<f4" || descr == "<f8", path, ": dtype ", descr, " is not supported (need float32 or float64)");
  const std::string fortran = header_value(header, "fortran_order", path);
  DG_CHECK(fortran == "False" || fortran == "True", path, ": bad fortran_order '", fortran, "' in the .npy header");
  DG_CHECK(fortran == "False", path, ": Fortran-ordered arrays are not supported (save with np.ascontiguousarray)");
  const std::vector<int64_t> dims = parse_shape(header_value(header, "shape", path), path);

  // The data must be in the file: this also bounds what a corrupt shape can make us allocate.
  const uint64_t elem = descr == "<f4" ? 4 : 8;
  uint64_t n = 1, nonzero = 1;  // the element count; the product of the non-zero entries
  for (int64_t d : dims) {
    if (d == 0) {
      n = 0;
      continue;
    }
    const uint64_t u = static_cast<uint64_t>(d);
    n = n > UINT64_MAX / u ? UINT64_MAX : n * u;
    nonzero = nonzero > UINT64_MAX / u ? UINT64_MAX : nonzero * u;
  }
  // An empty array may still have huge entries; their product must fit a shape's element count.
  DG_CHECK(nonzero <= static_cast<uint64_t>(INT64_MAX), path, ": shape ", Shape(dims).str(),
           " in the .npy header is too large");
  const uint64_t have = file_size - preamble - header_len;
  DG_CHECK(n != UINT64_MAX && n <= have / elem, path, ": truncated data: shape ", Shape(dims).str(), " needs ",
           (n == UINT64_MAX ? std::string("more than 2^64") : std::to_string(n)), " ", (elem == 4 ? "float32" : "float64"),
           " values but the file holds ", have / elem);
  check_fits_in_memory(checked_bytes(n, 8 + elem), path);

  NpyArray a{Shape(dims), {}};
  a.values.resize(n);
  if (elem == 4) {
    std::vector<float> buf(n);
    in.read(reinterpret_cast<char*>(buf.data()), static_cast<std::streamsize>(n * 4));
    DG_CHECK(static_cast<uint64_t>(in.gcount()) == n * 4, path, ": truncated data (expected ", n,
             " float32 values for shape ", a.shape.str(), ")");
    for (uint64_t i = 0; i < n; ++i) a.values[i] = buf[i];
  } else {
    in.read(reinterpret_cast<char*>(a.values.data()), static_cast<std::streamsize>(n * 8));
    DG_CHECK(static_cast<uint64_t>(in.gcount()) == n * 8, path, ": truncated data (expected ", n,
             " float64 values for shape ", a.shape.str(), ")");
  }
  return a;
}
}  // namespace

NpyArray read_npy(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  DG_CHECK(in, "cannot open ", path);
  std::error_code size_ec;
  const uint64_t file_size = std::filesystem::file_size(path, size_ec);
  DG_CHECK(!size_ec, "cannot read the size of ", path, ": ", size_ec.message());
  return parse_npy(in, file_size, path);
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
    out.emplace_back(key, parse_npy(in, st.size, path + ":" + name));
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
  // magic, version 1.0, the header's length (little-endian uint16), the header, the data
  std::string bytes("\x93NUMPY\x01\x00", 8);
  const uint16_t len = static_cast<uint16_t>(header.size());
  bytes.push_back(static_cast<char>(len & 0xff));
  bytes.push_back(static_cast<char>(len >> 8));
  bytes += header;
  if (as_f64) {
    bytes.append(reinterpret_cast<const char*>(values.data()), values.size() * 8);
  } else {
    const std::vector<float> f(values.begin(), values.end());
    bytes.append(reinterpret_cast<const char*>(f.data()), f.size() * 4);
  }
  write_file_atomically(path, bytes);
}

void write_npy(const std::string& path, const Tensor& t) {
  write_npy(path, t.shape(), std::vector<double>(t.data(), t.data() + t.numel()), false);
}

DG_NAMESPACE_END
