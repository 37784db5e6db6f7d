#include "tensor/h5.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <type_traits>

DG_NAMESPACE_BEGIN

namespace {

// Closes an HDF5 handle with the right function when it goes out of scope.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle(hid_t id, Closer close) : id_(id), close_(close) {}
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle& operator=(Handle&&) = delete;
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  Closer close_;
};

struct Silence {  // HDF5 prints its error stack by default; we report errors ourselves
  Silence() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }
};
const Silence g_silence;

hid_t native_real() { return std::is_same_v<real, double> ? H5T_NATIVE_DOUBLE : H5T_NATIVE_FLOAT; }

Handle link_props() {
  Handle lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
  H5Pset_create_intermediate_group(lcpl.get(), 1);
  return lcpl;
}

std::vector<hsize_t> to_dims(const Shape& s) { return std::vector<hsize_t>(s.dims().begin(), s.dims().end()); }

}  // namespace

H5File::H5File(const std::string& filename, Mode mode) : filename_(filename) {
  hid_t id = -1;
  if (mode == Mode::Create) {
    id = H5Fcreate(filename.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    DG_CHECK(id >= 0, "cannot create HDF5 file ", filename);
  } else {
    DG_CHECK(std::filesystem::exists(filename), "no such file: ", filename);
    DG_CHECK(H5Fis_hdf5(filename.c_str()) > 0, filename, " is not an HDF5 file (or is truncated)");
    id = H5Fopen(filename.c_str(), mode == Mode::Read ? H5F_ACC_RDONLY : H5F_ACC_RDWR, H5P_DEFAULT);
    DG_CHECK(id >= 0, "cannot open HDF5 file ", filename, " (corrupt or truncated?)");
  }
  id_ = id;
}

H5File::~H5File() {
  if (id_ >= 0) H5Fclose(static_cast<hid_t>(id_));
}

bool H5File::exists(const std::string& path) const {
  if (path == "/" || path.empty()) return true;
  // Check each prefix: H5Lexists fails on a missing intermediate group.
  size_t pos = 0;
  while ((pos = path.find('/', pos + 1)) != std::string::npos) {
    if (H5Lexists(id_, path.substr(0, pos).c_str(), H5P_DEFAULT) <= 0) return false;
  }
  return H5Lexists(id_, path.c_str(), H5P_DEFAULT) > 0;
}

bool H5File::is_dataset(const std::string& path) const {
  if (!exists(path)) return false;
  H5O_info_t info;
  if (H5Oget_info_by_name2(id_, path.c_str(), &info, H5O_INFO_BASIC, H5P_DEFAULT) < 0) return false;
  return info.type == H5O_TYPE_DATASET;
}

std::vector<std::string> H5File::children(const std::string& group) const {
  DG_CHECK(exists(group), "missing group ", where(group));
  Handle g(H5Gopen2(id_, group.c_str(), H5P_DEFAULT), H5Gclose);
  DG_CHECK(g.ok(), where(group), " is not a group");
  std::vector<std::string> names;
  H5Literate(
      g.get(), H5_INDEX_NAME, H5_ITER_INC, nullptr,
      [](hid_t, const char* name, const H5L_info_t*, void* out) -> herr_t {
        static_cast<std::vector<std::string>*>(out)->push_back(name);
        return 0;
      },
      &names);
  std::sort(names.begin(), names.end());
  return names;
}

std::vector<std::string> H5File::datasets_below(const std::string& group) const {
  std::vector<std::string> out;
  std::vector<std::string> todo{group};
  while (!todo.empty()) {
    const std::string g = todo.back();
    todo.pop_back();
    for (const std::string& c : children(g)) {
      const std::string p = (g == "/" ? "" : g) + "/" + c;
      if (is_dataset(p)) out.push_back(p);
      else todo.push_back(p);
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

void H5File::create_group(const std::string& path) {
  if (exists(path)) return;
  Handle lcpl = link_props();
  Handle g(H5Gcreate2(id_, path.c_str(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
  DG_CHECK(g.ok(), "cannot create group ", where(path));
}

void H5File::copy_from(const H5File& src, const std::string& src_path, const std::string& dst_path) {
  DG_CHECK(src.exists(src_path), "cannot copy ", src.where(src_path), ": it does not exist");
  DG_CHECK(!exists(dst_path), "cannot copy to ", where(dst_path), ": it exists");
  Handle lcpl = link_props();
  DG_CHECK(H5Ocopy(static_cast<hid_t>(src.id_), src_path.c_str(), id_, dst_path.c_str(), H5P_DEFAULT, lcpl.get()) >= 0,
           "cannot copy ", src.where(src_path), " to ", where(dst_path));
}

namespace {
void write_raw(hid_t file, const std::string& where, const std::string& path, hid_t file_type, hid_t mem_type,
               const std::vector<hsize_t>& dims, const void* data) {
  Handle space(dims.empty() ? H5Screate(H5S_SCALAR) : H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
               H5Sclose);
  Handle lcpl = link_props();
  Handle ds(H5Dcreate2(file, path.c_str(), file_type, space.get(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT), H5Dclose);
  DG_CHECK(ds.ok(), "cannot create dataset ", where, " (does it exist already?)");
  DG_CHECK(H5Dwrite(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) >= 0, "cannot write dataset ", where);
}

struct Opened {
  Handle ds, space;
  std::vector<hsize_t> dims;
};

Opened open_dataset(hid_t file, const std::string& where, const std::string& path) {
  Handle ds(H5Dopen2(file, path.c_str(), H5P_DEFAULT), H5Dclose);
  DG_CHECK(ds.ok(), "missing dataset ", where);
  Handle space(H5Dget_space(ds.get()), H5Sclose);
  const int nd = H5Sget_simple_extent_ndims(space.get());
  DG_CHECK(nd >= 0, "cannot read the shape of ", where);
  std::vector<hsize_t> dims(nd);
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  return Opened{std::move(ds), std::move(space), std::move(dims)};
}

Shape to_shape(const std::vector<hsize_t>& dims) {
  return Shape(std::vector<int64_t>(dims.begin(), dims.end()));
}

template <class T>
std::vector<T> read_all(hid_t file, const std::string& where, const std::string& path, hid_t mem_type, Shape* shape) {
  Opened o = open_dataset(file, where, path);
  const Shape s = to_shape(o.dims);
  std::vector<T> v(static_cast<size_t>(s.numel()));
  DG_CHECK(H5Dread(o.ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) >= 0, "cannot read ", where,
           " as ", (std::is_same_v<T, int64_t> ? "integers" : "numbers"));
  if (shape) *shape = s;
  return v;
}
}  // namespace

void H5File::write(const std::string& path, const Tensor& t) {
  write_raw(id_, where(path), path, H5T_IEEE_F32LE, native_real(), to_dims(t.shape()), t.data());
}

void H5File::write_f64(const std::string& path, const std::vector<double>& v, const Shape& shape) {
  DG_CHECK(static_cast<int64_t>(v.size()) == shape.numel(), "write ", where(path), ": ", v.size(),
           " values for shape ", shape.str());
  write_raw(id_, where(path), path, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, to_dims(shape), v.data());
}

void H5File::write_i64(const std::string& path, const std::vector<int64_t>& v, const Shape& shape) {
  DG_CHECK(static_cast<int64_t>(v.size()) == shape.numel(), "write ", where(path), ": ", v.size(),
           " values for shape ", shape.str());
  write_raw(id_, where(path), path, H5T_STD_I64LE, H5T_NATIVE_INT64, to_dims(shape), v.data());
}

void H5File::write_strings(const std::string& path, const std::vector<std::string>& v) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  std::vector<const char*> ptrs;
  for (const auto& s : v) ptrs.push_back(s.c_str());
  write_raw(id_, where(path), path, type.get(), type.get(), {static_cast<hsize_t>(v.size())}, ptrs.data());
}

Shape H5File::shape_of(const std::string& path) const {
  DG_CHECK(exists(path), "missing dataset ", where(path));
  return to_shape(open_dataset(id_, where(path), path).dims);
}

Tensor H5File::read(const std::string& path) const {
  DG_CHECK(exists(path), "missing dataset ", where(path));
  Opened o = open_dataset(id_, where(path), path);
  Tensor t = Tensor::empty(to_shape(o.dims), path);
  DG_CHECK(H5Dread(o.ds.get(), native_real(), H5S_ALL, H5S_ALL, H5P_DEFAULT, t.data()) >= 0, "cannot read ",
           where(path), " as floating point");
  return t;
}

Tensor H5File::read_rows(const std::string& path, int64_t start, int64_t count) const {
  DG_CHECK(exists(path), "missing dataset ", where(path));
  Opened o = open_dataset(id_, where(path), path);
  DG_CHECK(!o.dims.empty() && start >= 0 && count >= 0 && static_cast<hsize_t>(start + count) <= o.dims[0],
           "rows [", start, ", ", start + count, ") out of range for ", where(path), " of shape ",
           to_shape(o.dims).str());
  std::vector<hsize_t> offset(o.dims.size(), 0), cnt = o.dims;
  offset[0] = static_cast<hsize_t>(start);
  cnt[0] = static_cast<hsize_t>(count);
  H5Sselect_hyperslab(o.space.get(), H5S_SELECT_SET, offset.data(), nullptr, cnt.data(), nullptr);
  Handle mem(H5Screate_simple(static_cast<int>(cnt.size()), cnt.data(), nullptr), H5Sclose);
  Tensor t = Tensor::empty(to_shape(cnt), path);
  DG_CHECK(H5Dread(o.ds.get(), native_real(), mem.get(), o.space.get(), H5P_DEFAULT, t.data()) >= 0,
           "cannot read rows of ", where(path));
  return t;
}

std::vector<double> H5File::read_f64(const std::string& path, Shape* shape) const {
  DG_CHECK(exists(path), "missing dataset ", where(path));
  return read_all<double>(id_, where(path), path, H5T_NATIVE_DOUBLE, shape);
}

std::vector<int64_t> H5File::read_i64(const std::string& path, Shape* shape) const {
  DG_CHECK(exists(path), "missing dataset ", where(path));
  return read_all<int64_t>(id_, where(path), path, H5T_NATIVE_INT64, shape);
}

std::vector<std::string> H5File::read_strings(const std::string& path) const {
  DG_CHECK(exists(path), "missing dataset ", where(path));
  Opened o = open_dataset(id_, where(path), path);
  Handle ftype(H5Dget_type(o.ds.get()), H5Tclose);
  DG_CHECK(H5Tget_class(ftype.get()) == H5T_STRING, where(path), " does not hold strings");
  const size_t n = o.dims.empty() ? 1 : o.dims[0];
  std::vector<std::string> out;
  if (H5Tis_variable_str(ftype.get()) > 0) {
    Handle mtype(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mtype.get(), H5T_VARIABLE);
    H5Tset_cset(mtype.get(), H5Tget_cset(ftype.get()));  // HDF5 will not convert ASCII <-> UTF-8
    std::vector<char*> ptrs(n, nullptr);
    DG_CHECK(H5Dread(o.ds.get(), mtype.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, ptrs.data()) >= 0, "cannot read ",
             where(path));
    for (char* p : ptrs) {
      out.emplace_back(p ? p : "");
      H5free_memory(p);
    }
  } else {
    const size_t len = H5Tget_size(ftype.get());
    std::vector<char> buf(n * len);
    DG_CHECK(H5Dread(o.ds.get(), ftype.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) >= 0, "cannot read ",
             where(path));
    for (size_t i = 0; i < n; ++i) out.emplace_back(std::string(buf.data() + i * len, strnlen(buf.data() + i * len, len)));
  }
  return out;
}

namespace {
void write_attr(hid_t file, const std::string& where, const std::string& path, const std::string& name, hid_t type,
                const void* value) {
  Handle obj(H5Oopen(file, path.c_str(), H5P_DEFAULT), H5Oclose);
  DG_CHECK(obj.ok(), "cannot open ", where, " to set attribute ", name);
  if (H5Aexists(obj.get(), name.c_str()) > 0) H5Adelete(obj.get(), name.c_str());
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attr(H5Acreate2(obj.get(), name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  DG_CHECK(attr.ok() && H5Awrite(attr.get(), type, value) >= 0, "cannot write attribute ", name, " of ", where);
}

Handle open_attr(hid_t file, const std::string& where, const std::string& path, const std::string& name) {
  Handle obj(H5Oopen(file, path.c_str(), H5P_DEFAULT), H5Oclose);
  DG_CHECK(obj.ok(), "cannot open ", where);
  DG_CHECK(H5Aexists(obj.get(), name.c_str()) > 0, "missing attribute '", name, "' on ", where);
  return Handle(H5Aopen(obj.get(), name.c_str(), H5P_DEFAULT), H5Aclose);
}
}  // namespace

void H5File::set_attr(const std::string& path, const std::string& name, const std::string& value) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  const char* p = value.c_str();
  write_attr(id_, where(path), path, name, type.get(), &p);
}

void H5File::set_attr(const std::string& path, const std::string& name, int64_t value) {
  write_attr(id_, where(path), path, name, H5T_NATIVE_INT64, &value);
}

void H5File::set_attr(const std::string& path, const std::string& name, double value) {
  write_attr(id_, where(path), path, name, H5T_NATIVE_DOUBLE, &value);
}

bool H5File::has_attr(const std::string& path, const std::string& name) const {
  if (!exists(path)) return false;
  Handle obj(H5Oopen(id_, path.c_str(), H5P_DEFAULT), H5Oclose);
  return obj.ok() && H5Aexists(obj.get(), name.c_str()) > 0;
}

std::string H5File::attr_string(const std::string& path, const std::string& name) const {
  Handle attr = open_attr(id_, where(path), path, name);
  Handle ftype(H5Aget_type(attr.get()), H5Tclose);
  DG_CHECK(H5Tget_class(ftype.get()) == H5T_STRING, "attribute '", name, "' of ", where(path), " is not a string");
  if (H5Tis_variable_str(ftype.get()) > 0) {
    Handle mtype(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mtype.get(), H5T_VARIABLE);
    H5Tset_cset(mtype.get(), H5Tget_cset(ftype.get()));  // HDF5 will not convert ASCII <-> UTF-8
    char* p = nullptr;
    DG_CHECK(H5Aread(attr.get(), mtype.get(), &p) >= 0, "cannot read attribute '", name, "' of ", where(path));
    std::string s = p ? p : "";
    H5free_memory(p);
    return s;
  }
  const size_t len = H5Tget_size(ftype.get());
  std::string s(len, '\0');
  DG_CHECK(H5Aread(attr.get(), ftype.get(), s.data()) >= 0, "cannot read attribute '", name, "' of ", where(path));
  s.resize(strnlen(s.data(), len));
  return s;
}

int64_t H5File::attr_int(const std::string& path, const std::string& name) const {
  Handle attr = open_attr(id_, where(path), path, name);
  Handle ftype(H5Aget_type(attr.get()), H5Tclose);
  DG_CHECK(H5Tget_class(ftype.get()) == H5T_INTEGER, "attribute '", name, "' of ", where(path), " is not an integer");
  int64_t v = 0;
  DG_CHECK(H5Aread(attr.get(), H5T_NATIVE_INT64, &v) >= 0, "cannot read attribute '", name, "' of ", where(path));
  return v;
}

double H5File::attr_double(const std::string& path, const std::string& name) const {
  Handle attr = open_attr(id_, where(path), path, name);
  double v = 0;
  DG_CHECK(H5Aread(attr.get(), H5T_NATIVE_DOUBLE, &v) >= 0, "cannot read attribute '", name, "' of ", where(path),
           " as a number");
  return v;
}

DG_NAMESPACE_END
