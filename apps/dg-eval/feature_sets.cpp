#include "feature_sets.hpp"

#include <filesystem>

#include "tensor/error.hpp"
#include "tensor/npy.hpp"

namespace dg {

FeatureMatrix read_feature_set(const std::string& path) {
  DG_CHECK(std::filesystem::exists(path), path, ": no such file");
  const NpyArray a = read_npy(path);
  DG_CHECK(a.shape.ndim() == 2, path, ": expected an (n, d) array, got ", a.shape.ndim(), " dimension(s)");
  DG_CHECK(a.shape[0] >= 1 && a.shape[1] >= 1, path, ": the set is empty (", a.shape[0], " x ", a.shape[1], ")");
  FeatureMatrix x(a.shape[0], a.shape[1]);
  for (int64_t i = 0; i < x.size(); ++i) x.data()[i] = a.values[i];
  DG_CHECK(x.allFinite(), path, ": non-finite values (NaN or inf)");
  return x;
}

}  // namespace dg
