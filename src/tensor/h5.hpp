// A small RAII layer over the HDF5 C API for what the project stores: float tensors, float64
// and int64 arrays, strings, and attributes. Paths are HDF5 paths ("/model/seqTransEncoder.x");
// intermediate groups are created on write. Every failure is a dg::Error naming file and path.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "tensor/tensor.hpp"

DG_NAMESPACE_BEGIN

class H5File {
 public:
  enum class Mode { Read, ReadWrite, Create /* truncates */ };
  H5File(const std::string& filename, Mode mode);
  // Closes the file if close() was not called, ignoring errors (a written file must be closed
  // with close(), which reports them).
  ~H5File();
  H5File(const H5File&) = delete;
  H5File& operator=(const H5File&) = delete;

  const std::string& filename() const { return filename_; }
  // Flushes and closes the file (and any object of it still open); a failure (a full disk) is
  // a dg::Error naming the file. Any later call on this object fails.
  void close();
  bool exists(const std::string& path) const;  // a group or dataset
  bool is_dataset(const std::string& path) const;
  // Names directly inside a group, sorted.
  std::vector<std::string> children(const std::string& group) const;
  // Full paths of every dataset below a group, sorted.
  std::vector<std::string> datasets_below(const std::string& group) const;
  void create_group(const std::string& path);
  // Copies a group or dataset (with everything below it and its attributes) from another
  // file, e.g. a dataset's statistics and skeleton into a checkpoint. Fails if dst exists.
  void copy_from(const H5File& src, const std::string& src_path, const std::string& dst_path);

  // Datasets. write_* fails if the path exists. Element types are converted on read, so a
  // float32 file reads into a double build and vice versa.
  void write(const std::string& path, const Tensor& t);  // stored float32
  void write_f64(const std::string& path, const std::vector<double>& v, const Shape& shape);
  void write_i64(const std::string& path, const std::vector<int64_t>& v, const Shape& shape);
  void write_strings(const std::string& path, const std::vector<std::string>& v);
  Shape shape_of(const std::string& path) const;
  Tensor read(const std::string& path) const;  // as `real`, named after the path
  // Rows [start, start+count) of axis 0.
  Tensor read_rows(const std::string& path, int64_t start, int64_t count) const;
  std::vector<double> read_f64(const std::string& path, Shape* shape = nullptr) const;
  std::vector<int64_t> read_i64(const std::string& path, Shape* shape = nullptr) const;
  std::vector<std::string> read_strings(const std::string& path) const;

  // Attributes on a group or dataset ("/" for the file).
  void set_attr(const std::string& path, const std::string& name, const std::string& value);
  void set_attr(const std::string& path, const std::string& name, int64_t value);
  void set_attr(const std::string& path, const std::string& name, double value);
  bool has_attr(const std::string& path, const std::string& name) const;
  std::string attr_string(const std::string& path, const std::string& name) const;
  int64_t attr_int(const std::string& path, const std::string& name) const;
  double attr_double(const std::string& path, const std::string& name) const;

 private:
  std::string where(const std::string& path) const { return filename_ + ":" + path; }
  int64_t id_ = -1;  // hid_t
  std::string filename_;
};

// Writes an HDF5 file with write_atomically: creates it under a temporary name, calls write,
// closes it (checking the final flush) and renames it to `path` only if all of that succeeded.
void write_h5_atomically(const std::string& path, const std::function<void(H5File&)>& write);

DG_NAMESPACE_END
