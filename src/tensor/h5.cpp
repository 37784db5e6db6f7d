#include "tensor/h5.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <type_traits>

#include "tensor/atomic_file.hpp"
#include "tensor/h5_checked_reader.hpp"
#include "tensor/memory_limit.hpp"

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

struct Silence {
  Silence() {
    // No HDF5 clean-up at exit: every file is closed by its H5File, and HDF5 1.10's exit
    // handler crashes (H5F__close_cb) on a file whose final flush failed on a full disk.
    H5dont_atexit();
    // HDF5 prints its error stack by default; we report errors ourselves.
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
};
const Silence g_silence;

hid_t native_real() { return std::is_same_v<real, double> ? H5T_NATIVE_DOUBLE : H5T_NATIVE_FLOAT; }

Handle link_props() {
  Handle lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
  DG_CHECK(lcpl.ok() && H5Pset_create_intermediate_group(lcpl.get(), 1) >= 0, "HDF5: cannot make link properties");
  return lcpl;
}

// Creation properties (H5P_DATASET_CREATE, H5P_GROUP_CREATE) without timestamps: the same
// content makes the same bytes (a checkpoint's or dataset's hash says what it holds, not when
// it was written), and a time is not ours to record in a file the user diffs.
Handle untimed_props(hid_t cls) {
  Handle p(H5Pcreate(cls), H5Pclose);
  DG_CHECK(p.ok() && H5Pset_obj_track_times(p.get(), false) >= 0, "HDF5: cannot make creation properties");
  return p;
}

// A variable-length UTF-8 string type.
Handle utf8_string_type() {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  DG_CHECK(type.ok() && H5Tset_size(type.get(), H5T_VARIABLE) >= 0 && H5Tset_cset(type.get(), H5T_CSET_UTF8) >= 0,
           "HDF5: cannot make a string type");
  return type;
}

// Closes every object of the file still open (datasets, groups, types, attributes), so that
// H5Fclose really closes the file. An object left open would keep it open until HDF5's own
// cleanup at exit, which crashes on a file whose last flush failed.
void close_open_objects(hid_t file) {
  const ssize_t n = H5Fget_obj_count(file, H5F_OBJ_LOCAL | H5F_OBJ_DATASET | H5F_OBJ_GROUP | H5F_OBJ_DATATYPE | H5F_OBJ_ATTR);
  if (n <= 0) return;
  std::vector<hid_t> ids(static_cast<size_t>(n));
  const ssize_t got = H5Fget_obj_ids(file, H5F_OBJ_LOCAL | H5F_OBJ_DATASET | H5F_OBJ_GROUP | H5F_OBJ_DATATYPE | H5F_OBJ_ATTR,
                                     ids.size(), ids.data());
  for (ssize_t i = 0; i < got; ++i) {
    switch (H5Iget_type(ids[i])) {
      case H5I_DATASET: H5Dclose(ids[i]); break;
      case H5I_GROUP: H5Gclose(ids[i]); break;
      case H5I_DATATYPE: H5Tclose(ids[i]); break;
      case H5I_ATTR: H5Aclose(ids[i]); break;
      default: break;
    }
  }
}

// A variable-length string type for reading `file_type`'s strings in their own character set
// (HDF5 will not convert ASCII <-> UTF-8).
Handle variable_string_type(hid_t file_type) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  const H5T_cset_t cset = H5Tget_cset(file_type);
  DG_CHECK(type.ok() && cset >= 0 && H5Tset_size(type.get(), H5T_VARIABLE) >= 0 && H5Tset_cset(type.get(), cset) >= 0,
           "HDF5: cannot make a string type");
  return type;
}

// ": <why>" when the checking driver refused a read (a corrupt global heap collection or
// object header) since the last call.
std::string read_note() {
  const std::string why = take_read_complaint();
  return why.empty() ? "" : ": " + why;
}

// A failed lookup (a link, an attribute) means "missing" unless the checking driver refused a
// read on the way: then the file is corrupt, and the error says where.
void fail_if_refused(const std::string& where) {
  const std::string why = take_read_complaint();
  DG_CHECK(why.empty(), where, ": ", why);
}

std::vector<hsize_t> to_dims(const Shape& s) { return std::vector<hsize_t>(s.dims().begin(), s.dims().end()); }

}  // namespace

H5File::H5File(const std::string& filename, Mode mode) : filename_(filename) {
  hid_t id = -1;
  if (mode == Mode::Create) {
    errno = 0;
    id = H5Fcreate(filename.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    DG_CHECK(id >= 0, "cannot create HDF5 file ", filename, ": ",
             errno ? std::strerror(errno) : "does its directory exist, is it writable, is the disk full?");
  } else {
    DG_CHECK(std::filesystem::exists(filename), "no such file: ", filename);
    DG_CHECK(H5Fis_hdf5(filename.c_str()) > 0, filename, " is not an HDF5 file (or is truncated)");
    // Reading goes through the checking driver (tensor/h5_checked_reader.hpp): libhdf5 would
    // hang on some corrupt files.
    Handle fapl(mode == Mode::Read ? static_cast<hid_t>(checked_read_fapl()) : -1, H5Pclose);
    take_read_complaint();
    id = H5Fopen(filename.c_str(), mode == Mode::Read ? H5F_ACC_RDONLY : H5F_ACC_RDWR,
                 fapl.ok() ? fapl.get() : H5P_DEFAULT);
    const std::string note = read_note();
    DG_CHECK(id >= 0, "cannot open HDF5 file ", filename, note.empty() ? " (corrupt or truncated?)" : note);
  }
  id_ = id;
}

H5File::~H5File() {
  if (id_ < 0) return;
  close_open_objects(static_cast<hid_t>(id_));
  // A failure here (the final flush on a full disk) leaves HDF5 holding a half-destroyed file:
  // never touch its id again (a second H5Fclose crashes), and see H5dont_atexit above. The
  // file is garbage either way; write_h5_atomically removes it.
  H5Fclose(static_cast<hid_t>(id_));
}

void H5File::close() {
  if (id_ < 0) return;
  const hid_t id = static_cast<hid_t>(id_);
  id_ = -1;
  close_open_objects(id);
  const bool flushed = H5Fflush(id, H5F_SCOPE_LOCAL) >= 0;
  const bool closed = H5Fclose(id) >= 0;  // once only, as in ~H5File
  DG_CHECK(flushed && closed, "cannot finish writing ", filename_,
           " (HDF5 could not flush it: is the disk full?)");
}

void write_h5_atomically(const std::string& path, const std::function<void(H5File&)>& write) {
  try {
    write_atomically(path, [&](const std::string& tmp) {
      H5File f(tmp, H5File::Mode::Create);
      write(f);
      f.close();
    });
  } catch (const Error& e) {
    DG_FAIL("cannot write ", path, " (nothing written): ", e.what());
  }
}

bool H5File::exists(const std::string& path) const {
  if (path == "/" || path.empty()) return true;
  // Check each prefix: H5Lexists fails on a missing intermediate group.
  size_t pos = 0;
  while ((pos = path.find('/', pos + 1)) != std::string::npos) {
    if (H5Lexists(id_, path.substr(0, pos).c_str(), H5P_DEFAULT) <= 0) {
      fail_if_refused(where(path));
      return false;
    }
  }
  if (H5Lexists(id_, path.c_str(), H5P_DEFAULT) > 0) return true;
  fail_if_refused(where(path));
  return false;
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
  DG_CHECK(g.ok(), where(group), " is not a group", read_note());
  std::vector<std::string> names;
  const herr_t rc = H5Literate(
      g.get(), H5_INDEX_NAME, H5_ITER_INC, nullptr,
      [](hid_t, const char* name, const H5L_info_t*, void* out) -> herr_t {
        static_cast<std::vector<std::string>*>(out)->push_back(name);
        return 0;
      },
      &names);
  DG_CHECK(rc >= 0, "cannot list group ", where(group), " (corrupt file?)", read_note());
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
  Handle gcpl = untimed_props(H5P_GROUP_CREATE);
  Handle g(H5Gcreate2(id_, path.c_str(), lcpl.get(), gcpl.get(), H5P_DEFAULT), H5Gclose);
  DG_CHECK(g.ok(), "cannot create group ", where(path));
}

namespace {
void write_raw(hid_t file, const std::string& where, const std::string& path, hid_t file_type, hid_t mem_type,
               const std::vector<hsize_t>& dims, const void* data) {
  Handle space(dims.empty() ? H5Screate(H5S_SCALAR) : H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
               H5Sclose);
  DG_CHECK(space.ok(), "cannot write dataset ", where, ": bad shape");
  Handle lcpl = link_props();
  Handle dcpl = untimed_props(H5P_DATASET_CREATE);
  Handle ds(H5Dcreate2(file, path.c_str(), file_type, space.get(), lcpl.get(), dcpl.get(), H5P_DEFAULT), H5Dclose);
  DG_CHECK(ds.ok(), "cannot create dataset ", where, " (does it exist already? is the disk full?)");
  DG_CHECK(H5Dwrite(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) >= 0, "cannot write dataset ", where,
           " (is the disk full?)");
}

struct Opened {
  Handle ds, space;
  std::vector<hsize_t> dims;
};

// Compression ratios beyond this are not data but a corrupt header: deflate's limit is 1032:1.
constexpr uint64_t kMaxExpansion = 1100;
// Below this the stored size is not worth checking (and not worth a chunk-index walk).
constexpr uint64_t kCheckStorageFrom = 1 << 20;

// A corrupt header can claim a shape whose data the file does not hold: libhdf5 then reads fill
// values into whatever we allocated. Refuse a dataset claiming far more bytes (`numel` elements
// of its file type) than the file stores for it, before allocating for it.
void check_data_in_file(hid_t ds, const std::string& where, uint64_t numel) {
  Handle type(H5Dget_type(ds), H5Tclose);
  DG_CHECK(type.ok(), "cannot read the element type of ", where, " (corrupt file?)");
  if (H5Tis_variable_str(type.get()) > 0) return;  // the strings live in a heap; libhdf5 sizes them
  const uint64_t claimed = checked_bytes(numel, H5Tget_size(type.get()));
  if (claimed < kCheckStorageFrom) return;
  const uint64_t stored = H5Dget_storage_size(ds);  // 0 when nothing is written (or on failure)
  DG_CHECK(claimed / kMaxExpansion <= stored, where, ": the shape claims ", claimed, " bytes of data but the file ",
           "stores ", stored, " for it (corrupt or truncated file?)");
}

Opened open_dataset(hid_t file, const std::string& where, const std::string& path) {
  Handle ds(H5Dopen2(file, path.c_str(), H5P_DEFAULT), H5Dclose);
  DG_CHECK(ds.ok(), "cannot open dataset ", where, " (missing, or a corrupt file?)", read_note());
  Handle space(H5Dget_space(ds.get()), H5Sclose);
  const int nd = space.ok() ? H5Sget_simple_extent_ndims(space.get()) : -1;
  DG_CHECK(nd >= 0, "cannot read the shape of ", where);
  std::vector<hsize_t> dims(nd);
  DG_CHECK(H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr) >= 0, "cannot read the shape of ", where);
  // A corrupt header can claim any shape: refuse one that cannot be held before allocating it.
  uint64_t numel = 1;
  for (hsize_t d : dims) {
    DG_CHECK(d <= static_cast<hsize_t>(INT64_MAX) && (d == 0 || numel <= UINT64_MAX / d), where, ": absurd shape (corrupt file?)");
    numel *= d;
  }
  check_data_in_file(ds.get(), where, numel);
  check_fits_in_memory(checked_bytes(numel, 8), where);
  return Opened{std::move(ds), std::move(space), std::move(dims)};
}

// A contiguous dataset of `n` variable-length strings: its values' heap references are checked
// against the heap before libhdf5 allocates what each claims (h5_checked_reader.hpp). Other
// layouts (compact, chunked: our writer makes neither for strings) are left to libhdf5.
void check_variable_length_values(hid_t file, const std::string& filename, hid_t ds, const std::string& where,
                                  uint64_t n) {
  Handle dcpl(H5Dget_create_plist(ds), H5Pclose);
  if (!dcpl.ok() || H5Pget_layout(dcpl.get()) != H5D_CONTIGUOUS) return;
  const haddr_t offset = H5Dget_offset(ds);
  if (offset == HADDR_UNDEF) return;  // nothing stored: libhdf5 reads empty strings
  Handle fcpl(H5Fget_create_plist(file), H5Pclose);
  size_t offsets = 0, lengths = 0;
  DG_CHECK(fcpl.ok() && H5Pget_sizes(fcpl.get(), &offsets, &lengths) >= 0, "cannot read the file's layout for ", where);
  const std::string problem = variable_length_values_problem(
      filename, offset, n, H5FieldSizes{static_cast<unsigned>(offsets), static_cast<unsigned>(lengths)}, 1);
  DG_CHECK(problem.empty(), where, ": ", problem, " (corrupt file?)");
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
  Handle type = utf8_string_type();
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
  DG_CHECK(H5Sselect_hyperslab(o.space.get(), H5S_SELECT_SET, offset.data(), nullptr, cnt.data(), nullptr) >= 0,
           "cannot select rows of ", where(path));
  Handle mem(H5Screate_simple(static_cast<int>(cnt.size()), cnt.data(), nullptr), H5Sclose);
  DG_CHECK(mem.ok(), "cannot select rows of ", where(path));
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
  DG_CHECK(ftype.ok() && H5Tget_class(ftype.get()) == H5T_STRING, where(path), " does not hold strings");
  DG_CHECK(o.dims.size() <= 1, where(path), " holds strings of shape ", to_shape(o.dims).str(), ", expected a list");
  const size_t n = o.dims.empty() ? 1 : o.dims[0];
  std::vector<std::string> out;
  if (H5Tis_variable_str(ftype.get()) > 0) {
    Handle mtype = variable_string_type(ftype.get());
    check_fits_in_memory(checked_bytes(n, sizeof(char*)), where(path));
    // libhdf5 allocates each string it reads; a read failing partway (a corrupt heap collection
    // after the first strings) leaves those allocated, so every non-null one is freed, always.
    struct Strings {
      std::vector<char*> ptrs;
      ~Strings() {
        for (char* p : ptrs) H5free_memory(p);
      }
    } strings{std::vector<char*>(n, nullptr)};
    check_variable_length_values(id_, filename_, o.ds.get(), where(path), n);
    take_read_complaint();
    DG_CHECK(H5Dread(o.ds.get(), mtype.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, strings.ptrs.data()) >= 0, "cannot read ",
             where(path), read_note());
    out.reserve(n);
    for (const char* p : strings.ptrs) out.emplace_back(p ? p : "");
  } else {
    const size_t len = H5Tget_size(ftype.get());
    DG_CHECK(len > 0 && n <= SIZE_MAX / len, where(path), ": bad string size (corrupt file?)");
    check_fits_in_memory(checked_bytes(n, len), where(path));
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
  if (H5Aexists(obj.get(), name.c_str()) > 0)
    DG_CHECK(H5Adelete(obj.get(), name.c_str()) >= 0, "cannot replace attribute ", name, " of ", where);
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attr(H5Acreate2(obj.get(), name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  DG_CHECK(attr.ok() && H5Awrite(attr.get(), type, value) >= 0, "cannot write attribute ", name, " of ", where);
}

Handle open_attr(hid_t file, const std::string& where, const std::string& path, const std::string& name) {
  Handle obj(H5Oopen(file, path.c_str(), H5P_DEFAULT), H5Oclose);
  DG_CHECK(obj.ok(), "cannot open ", where, read_note());
  const htri_t exists = H5Aexists(obj.get(), name.c_str());
  DG_CHECK(exists >= 0, "cannot look up attribute '", name, "' on ", where, read_note());
  DG_CHECK(exists > 0, "missing attribute '", name, "' on ", where);
  Handle attr(H5Aopen(obj.get(), name.c_str(), H5P_DEFAULT), H5Aclose);
  DG_CHECK(attr.ok(), "cannot open attribute '", name, "' on ", where, read_note());
  // Every attribute we read is one value, read into one variable: H5Aread would write an
  // attribute of n values (a corrupt or foreign file) past it.
  Handle space(H5Aget_space(attr.get()), H5Sclose);
  const hssize_t n = space.ok() ? H5Sget_simple_extent_npoints(space.get()) : -1;
  DG_CHECK(n == 1, "attribute '", name, "' of ", where, " holds ", n < 0 ? std::string("an unreadable number of") :
           std::to_string(n), " values, expected one (corrupt file?)");
  return attr;
}
}  // namespace

void H5File::set_attr(const std::string& path, const std::string& name, const std::string& value) {
  Handle type = utf8_string_type();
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
  DG_CHECK(obj.ok(), "cannot open ", where(path), read_note());
  const htri_t exists = H5Aexists(obj.get(), name.c_str());
  DG_CHECK(exists >= 0, "cannot look up attribute '", name, "' on ", where(path), read_note());
  return exists > 0;
}

std::string H5File::attr_string(const std::string& path, const std::string& name) const {
  Handle attr = open_attr(id_, where(path), path, name);
  Handle ftype(H5Aget_type(attr.get()), H5Tclose);
  DG_CHECK(ftype.ok() && H5Tget_class(ftype.get()) == H5T_STRING, "attribute '", name, "' of ", where(path),
           " is not a string");
  if (H5Tis_variable_str(ftype.get()) > 0) {
    Handle mtype = variable_string_type(ftype.get());
    char* p = nullptr;
    take_read_complaint();
    DG_CHECK(H5Aread(attr.get(), mtype.get(), &p) >= 0, "cannot read attribute '", name, "' of ", where(path),
             read_note());
    std::string s = p ? p : "";
    H5free_memory(p);
    return s;
  }
  const size_t len = H5Tget_size(ftype.get());
  check_fits_in_memory(len, where(path) + " attribute " + name);
  std::string s(len, '\0');
  DG_CHECK(H5Aread(attr.get(), ftype.get(), s.data()) >= 0, "cannot read attribute '", name, "' of ", where(path));
  s.resize(strnlen(s.data(), len));
  return s;
}

int64_t H5File::attr_int(const std::string& path, const std::string& name) const {
  Handle attr = open_attr(id_, where(path), path, name);
  Handle ftype(H5Aget_type(attr.get()), H5Tclose);
  DG_CHECK(ftype.ok() && H5Tget_class(ftype.get()) == H5T_INTEGER, "attribute '", name, "' of ", where(path), " is not an integer");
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

namespace {
// The names of the attributes on an object, sorted.
std::vector<std::string> attribute_names(hid_t file, const std::string& where, const std::string& path) {
  Handle obj(H5Oopen(file, path.c_str(), H5P_DEFAULT), H5Oclose);
  DG_CHECK(obj.ok(), "cannot open ", where, read_note());
  std::vector<std::string> names;
  hsize_t idx = 0;
  const herr_t rc = H5Aiterate2(
      obj.get(), H5_INDEX_NAME, H5_ITER_INC, &idx,
      [](hid_t, const char* name, const H5A_info_t*, void* out) -> herr_t {
        static_cast<std::vector<std::string>*>(out)->push_back(name);
        return 0;
      },
      &names);
  DG_CHECK(rc >= 0, "cannot list the attributes of ", where, read_note());
  std::sort(names.begin(), names.end());
  return names;
}

// The class and size of a dataset's or attribute's element type.
std::pair<H5T_class_t, size_t> element_type(hid_t type_id, const std::string& where) {
  Handle type(type_id, H5Tclose);
  DG_CHECK(type.ok(), "cannot read the element type of ", where);
  return {H5Tget_class(type.get()), H5Tget_size(type.get())};
}
}  // namespace

// A copy through the project's own reads and writes rather than H5Ocopy, which crashes
// (HDF5 1.10.8) when the destination's disk fills up mid-copy. Handles what the project
// stores: float32/float64/int64/string datasets and string/integer/float attributes.
void H5File::copy_from(const H5File& src, const std::string& src_path, const std::string& dst_path) {
  DG_CHECK(src.exists(src_path), "cannot copy ", src.where(src_path), ": it does not exist");
  DG_CHECK(!exists(dst_path), "cannot copy to ", where(dst_path), ": it exists");
  const hid_t sid = static_cast<hid_t>(src.id_);
  if (src.is_dataset(src_path)) {
    Handle ds(H5Dopen2(sid, src_path.c_str(), H5P_DEFAULT), H5Dclose);
    DG_CHECK(ds.ok(), "cannot open ", src.where(src_path));
    const auto [cls, size] = element_type(H5Dget_type(ds.get()), src.where(src_path));
    Shape shape;
    if (cls == H5T_FLOAT) {
      const std::vector<double> v = src.read_f64(src_path, &shape);
      write_raw(id_, where(dst_path), dst_path, size == 4 ? H5T_IEEE_F32LE : H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                to_dims(shape), v.data());
    } else if (cls == H5T_INTEGER) {
      const std::vector<int64_t> v = src.read_i64(src_path, &shape);
      write_i64(dst_path, v, shape);
    } else if (cls == H5T_STRING) {
      write_strings(dst_path, src.read_strings(src_path));
    } else {
      DG_FAIL("cannot copy ", src.where(src_path), ": its element type is not a number or a string");
    }
  } else {
    create_group(dst_path);
    for (const std::string& c : src.children(src_path))
      copy_from(src, (src_path == "/" ? "" : src_path) + "/" + c, (dst_path == "/" ? "" : dst_path) + "/" + c);
  }
  for (const std::string& name : attribute_names(sid, src.where(src_path), src_path)) {
    Handle attr = open_attr(sid, src.where(src_path), src_path, name);
    const auto [cls, size] = element_type(H5Aget_type(attr.get()), src.where(src_path) + " attribute " + name);
    (void)size;
    if (cls == H5T_STRING) set_attr(dst_path, name, src.attr_string(src_path, name));
    else if (cls == H5T_INTEGER) set_attr(dst_path, name, src.attr_int(src_path, name));
    else if (cls == H5T_FLOAT) set_attr(dst_path, name, src.attr_double(src_path, name));
    else DG_FAIL("cannot copy attribute '", name, "' of ", src.where(src_path), ": not a number or a string");
  }
}

DG_NAMESPACE_END
