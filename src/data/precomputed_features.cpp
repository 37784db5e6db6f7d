#include "data/precomputed_features.hpp"

#include <cmath>
#include <filesystem>

#include "tensor/error.hpp"
#include "tensor/h5.hpp"
#include "tensor/npy.hpp"

DG_NAMESPACE_BEGIN

FeatureMatrix read_precomputed_features(const std::string& path, const std::string& h5_dataset) {
  const std::string ext = std::filesystem::path(path).extension().string();
  Shape shape;
  std::vector<double> values;
  if (ext == ".npy") {
    NpyArray a = read_npy(path);
    shape = a.shape;
    values = std::move(a.values);
  } else if (ext == ".h5" || ext == ".hdf5") {
    H5File f(path, H5File::Mode::Read);
    DG_CHECK(f.is_dataset(h5_dataset), "'", path, "' has no dataset '", h5_dataset, "'");
    values = f.read_f64(h5_dataset, &shape);
  } else {
    DG_FAIL("'", path, "': precomputed features must be .npy or .h5/.hdf5");
  }
  DG_CHECK(shape.ndim() == 2 && shape[0] > 0 && shape[1] > 0, "'", path, "': expected a (frames, dims) array, got shape ",
           shape.str());
  const std::string where = ext == ".npy" ? "'" + path + "'" : "'" + path + "':" + h5_dataset;
  for (size_t i = 0; i < values.size(); ++i)
    DG_CHECK(std::isfinite(values[i]), where, ": value ", values[i], " at frame ", i / shape[1], ", dimension ",
             i % shape[1], " is not finite (NaN or infinite)");
  FeatureMatrix m(shape[0], shape[1]);
  std::copy(values.begin(), values.end(), m.data());
  return m;
}

FeatureMatrix interpolate_align_corners(const FeatureMatrix& src, int64_t n_out) {
  DG_CHECK(src.rows() > 0 && n_out >= 0, "interpolate: empty input or negative length");
  FeatureMatrix out(n_out, src.cols());  // (n_out, A)
  const int64_t S = src.rows();
  for (int64_t i = 0; i < n_out; ++i) {
    const double pos = n_out > 1 ? double(i) * double(S - 1) / double(n_out - 1) : 0.0;
    const int64_t lo = std::min<int64_t>(static_cast<int64_t>(std::floor(pos)), S - 1);
    const int64_t hi = std::min<int64_t>(lo + 1, S - 1);
    const double a = pos - lo;
    out.row(i) = (1.0 - a) * src.row(lo) + a * src.row(hi);
  }
  return out;
}

FeatureMatrix precomputed_to_motion_rate(const FeatureMatrix& src, double src_fps, double fps, int64_t n_out,
                                         const std::string& what, double tolerance_s) {
  DG_CHECK(src_fps > 0 && fps > 0, what, ": frame rates must be positive (", src_fps, ", ", fps, ")");
  const double src_seconds = src.rows() / src_fps, motion_seconds = n_out / fps;
  DG_CHECK(std::abs(src_seconds - motion_seconds) <= tolerance_s, what, ": ", src.rows(), " frames at ", src_fps,
           " fps (", src_seconds, " s) do not cover the motion's ", n_out, " frames at ", fps, " fps (",
           motion_seconds, " s)");
  return interpolate_align_corners(src, n_out);
}

DG_NAMESPACE_END
