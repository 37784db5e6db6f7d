// Feature normalisation statistics (SPEC §5): float64 population mean and standard deviation
// over all training frames, applied as (x − mean) / max(std, floor) with floor = 0.01.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

class H5File;

struct NormStats {
  std::vector<double> mean, std;  // (dim)
  double std_floor = 0.01;
  // Where they were read from, for errors: "ck.h5:/stats/motion", "dir/mean.csv + dir/std.csv".
  std::string source;

  int64_t dim() const { return static_cast<int64_t>(mean.size()); }
  // In place over (frames, dim) row-major values.
  void normalize(double* values, int64_t frames) const;
  void denormalize(double* values, int64_t frames) const;
  void normalize(std::vector<double>& values) const;
  void denormalize(std::vector<double>& values) const;
};

// Accumulates frames clip by clip. Each clip's mean and sum of squared deviations are merged
// exactly (Chan et al.), which stays accurate where Σx² − n·mean² would cancel (hips height
// ~85 cm with millimetre variation).
class NormStatsAccumulator {
 public:
  explicit NormStatsAccumulator(int64_t dim);
  void add(const double* values, int64_t frames);  // (frames, dim)
  void add(const std::vector<double>& values);
  int64_t frames() const { return count_; }
  NormStats finish(double std_floor = 0.01) const;  // a dg::Error when no frames were added

 private:
  int64_t dim_, count_ = 0;
  std::vector<double> mean_, m2_;
};

// HDF5: <group>/mean, <group>/std (float64, (dim)), attribute std_floor on <group>.
void write_norm_stats(H5File& file, const std::string& group, const NormStats& stats);
NormStats read_norm_stats(const H5File& file, const std::string& group);
// CSV: one row of dim values each (the form of fixtures/stats/dsg_{mean,std}.csv).
void write_norm_stats_csv(const std::string& mean_path, const std::string& std_path, const NormStats& stats);
NormStats read_norm_stats_csv(const std::string& mean_path, const std::string& std_path);
// NumPy: one array in each .npy, or in each single-member .npz (DSG's published form).
NormStats read_norm_stats_numpy(const std::string& mean_path, const std::string& std_path);
// A directory holding mean.csv and std.csv (or .npy/.npz; each optionally prefixed dsg_), an HDF5 file with
// the statistics at `h5_group`, or "FILE.h5:/group".
NormStats load_norm_stats(const std::string& path, const std::string& h5_group = "/stats/motion");

DG_NAMESPACE_END
