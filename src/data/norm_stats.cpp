#include "data/norm_stats.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "data/csv_matrix.hpp"
#include "tensor/error.hpp"
#include "tensor/h5.hpp"
#include "tensor/npy.hpp"

DG_NAMESPACE_BEGIN

void NormStats::normalize(double* v, int64_t frames) const {
  const int64_t D = dim();
  std::vector<double> inv(D);
  for (int64_t c = 0; c < D; ++c) inv[c] = 1.0 / std::max(std[c], std_floor);
  for (int64_t t = 0; t < frames; ++t)
    for (int64_t c = 0; c < D; ++c) v[t * D + c] = (v[t * D + c] - mean[c]) * inv[c];
}

void NormStats::denormalize(double* v, int64_t frames) const {
  const int64_t D = dim();
  for (int64_t t = 0; t < frames; ++t)
    for (int64_t c = 0; c < D; ++c) v[t * D + c] = v[t * D + c] * std::max(std[c], std_floor) + mean[c];
}

void NormStats::normalize(std::vector<double>& v) const {
  DG_CHECK(dim() > 0 && v.size() % dim() == 0, "normalize: ", v.size(), " values are not rows of ", dim());
  normalize(v.data(), static_cast<int64_t>(v.size()) / dim());
}

void NormStats::denormalize(std::vector<double>& v) const {
  DG_CHECK(dim() > 0 && v.size() % dim() == 0, "denormalize: ", v.size(), " values are not rows of ", dim());
  denormalize(v.data(), static_cast<int64_t>(v.size()) / dim());
}

NormStatsAccumulator::NormStatsAccumulator(int64_t dim) : dim_(dim), mean_(dim, 0.0), m2_(dim, 0.0) {
  DG_CHECK(dim > 0, "NormStatsAccumulator: dimension ", dim);
}

void NormStatsAccumulator::add(const double* v, int64_t n) {
  if (n <= 0) return;
  // The clip's own mean and M2, then Chan's merge with what came before.
  std::vector<double> mean(dim_, 0.0), m2(dim_, 0.0);
  for (int64_t t = 0; t < n; ++t)
    for (int64_t c = 0; c < dim_; ++c) mean[c] += v[t * dim_ + c];
  for (int64_t c = 0; c < dim_; ++c) mean[c] /= static_cast<double>(n);
  for (int64_t t = 0; t < n; ++t)
    for (int64_t c = 0; c < dim_; ++c) {
      const double d = v[t * dim_ + c] - mean[c];
      m2[c] += d * d;
    }
  const double na = static_cast<double>(count_), nb = static_cast<double>(n), nab = na + nb;
  for (int64_t c = 0; c < dim_; ++c) {
    const double delta = mean[c] - mean_[c];
    mean_[c] += delta * nb / nab;
    m2_[c] += m2[c] + delta * delta * na * nb / nab;
  }
  count_ += n;
}

void NormStatsAccumulator::add(const std::vector<double>& v) {
  DG_CHECK(v.size() % dim_ == 0, "NormStatsAccumulator: ", v.size(), " values are not rows of ", dim_);
  add(v.data(), static_cast<int64_t>(v.size()) / dim_);
}

NormStats NormStatsAccumulator::finish(double std_floor) const {
  DG_CHECK(count_ > 0, "normalisation statistics: no frames were added");
  NormStats s;
  s.mean = mean_;
  s.std.resize(dim_);
  for (int64_t c = 0; c < dim_; ++c) s.std[c] = std::sqrt(m2_[c] / static_cast<double>(count_));
  s.std_floor = std_floor;
  return s;
}

void write_norm_stats(H5File& file, const std::string& group, const NormStats& s) {
  DG_CHECK(s.mean.size() == s.std.size() && !s.mean.empty(), "write_norm_stats: mean and std sizes ", s.mean.size(),
           " and ", s.std.size());
  file.write_f64(group + "/mean", s.mean, Shape({s.dim()}));
  file.write_f64(group + "/std", s.std, Shape({s.dim()}));
  file.set_attr(group, "std_floor", s.std_floor);
}

NormStats read_norm_stats(const H5File& file, const std::string& group) {
  NormStats s;
  s.mean = file.read_f64(group + "/mean");
  s.std = file.read_f64(group + "/std");
  DG_CHECK(s.mean.size() == s.std.size() && !s.mean.empty(), file.filename(), ":", group, ": mean has ",
           s.mean.size(), " values and std ", s.std.size());
  for (size_t i = 0; i < s.mean.size(); ++i) {
    DG_CHECK(std::isfinite(s.mean[i]), file.filename(), ":", group, "/mean: value ", i, " is ", s.mean[i]);
    DG_CHECK(std::isfinite(s.std[i]) && s.std[i] >= 0, file.filename(), ":", group, "/std: value ", i, " is ", s.std[i]);
  }
  if (file.has_attr(group, "std_floor")) s.std_floor = file.attr_double(group, "std_floor");
  DG_CHECK(std::isfinite(s.std_floor) && s.std_floor >= 0, file.filename(), ":", group, ": attribute std_floor is ",
           s.std_floor);
  s.source = file.filename() + ":" + group;
  return s;
}

void write_norm_stats_csv(const std::string& mean_path, const std::string& std_path, const NormStats& s) {
  write_csv_matrix(mean_path, 1, s.dim(), s.mean);
  write_csv_matrix(std_path, 1, s.dim(), s.std);
}

NormStats read_norm_stats_csv(const std::string& mean_path, const std::string& std_path) {
  const CsvMatrix mean = read_csv_matrix(mean_path), std = read_csv_matrix(std_path);
  DG_CHECK(mean.rows == 1 && mean.cols > 0, mean_path, ": expected one row of means, found ", mean.rows, " rows");
  DG_CHECK(std.rows == 1 && std.cols == mean.cols, std_path, ": expected one row of ", mean.cols,
           " standard deviations, found ", std.rows, " × ", std.cols);
  for (double v : std.values) DG_CHECK(v >= 0 && std::isfinite(v), std_path, ": a standard deviation is ", v);
  for (size_t i = 0; i < mean.values.size(); ++i)
    DG_CHECK(std::isfinite(mean.values[i]), mean_path, ": mean ", i, " is ", mean.values[i]);
  NormStats s;
  s.mean = mean.values;
  s.std = std.values;
  s.source = mean_path + " + " + std_path;
  return s;
}

namespace {
// The single array of a .npy, or of an .npz with one member, flattened.
std::vector<double> read_numpy_vector(const std::string& path) {
  if (path.ends_with(".npz")) {
    auto members = read_npz(path);
    DG_CHECK(members.size() == 1, path, ": expected one array, found ", members.size());
    return std::move(members[0].second.values);
  }
  return read_npy(path).values;
}
}  // namespace

NormStats read_norm_stats_numpy(const std::string& mean_path, const std::string& std_path) {
  NormStats s;
  s.mean = read_numpy_vector(mean_path);
  s.std = read_numpy_vector(std_path);
  DG_CHECK(!s.mean.empty() && s.mean.size() == s.std.size(), mean_path, " holds ", s.mean.size(), " values but ",
           std_path, " ", s.std.size());
  for (size_t i = 0; i < s.std.size(); ++i)
    DG_CHECK(std::isfinite(s.mean[i]) && std::isfinite(s.std[i]) && s.std[i] >= 0, mean_path, " / ", std_path,
             ": value ", i, " is not a finite mean / non-negative std");
  s.source = mean_path + " + " + std_path;
  return s;
}

NormStats load_norm_stats(const std::string& path, const std::string& h5_group) {
  namespace fs = std::filesystem;
  if (fs::is_directory(path)) {
    for (const char* prefix : {"", "dsg_"}) {
      const fs::path m = fs::path(path) / (std::string(prefix) + "mean.csv"), s = fs::path(path) / (std::string(prefix) + "std.csv");
      if (fs::exists(m) && fs::exists(s)) return read_norm_stats_csv(m.string(), s.string());
    }
    // NumPy, as DSG ships them: one array per file (.npy, or an .npz holding one member).
    for (const char* prefix : {"", "dsg_"})
      for (const char* ext : {".npy", ".npz"}) {
        const fs::path m = fs::path(path) / (std::string(prefix) + "mean" + ext),
                       s = fs::path(path) / (std::string(prefix) + "std" + ext);
        if (fs::exists(m) && fs::exists(s)) return read_norm_stats_numpy(m.string(), s.string());
      }
    DG_FAIL(path, ": no mean and std statistics in this directory (mean.csv + std.csv, mean.npy + std.npy or "
            "mean.npz + std.npz, optionally prefixed dsg_)");
  }
  std::string file = path, group = h5_group;
  const size_t colon = path.rfind(":/");
  if (colon != std::string::npos) file = path.substr(0, colon), group = path.substr(colon + 1);
  DG_CHECK(fs::exists(file), "the statistics '", path, "' do not exist");
  H5File h5(file, H5File::Mode::Read);
  return read_norm_stats(h5, group);
}

DG_NAMESPACE_END
