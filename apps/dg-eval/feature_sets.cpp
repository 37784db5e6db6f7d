#include "feature_sets.hpp"

#include <algorithm>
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

std::vector<std::string> motion_files(const std::string& dir) {
  namespace fs = std::filesystem;
  DG_CHECK(fs::is_directory(dir), dir, ": no such folder");
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string ext = e.path().extension().string();
    if (e.is_regular_file() && (ext == ".bvh" || ext == ".npy")) files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  DG_CHECK(!files.empty(), dir, ": no .bvh or .npy motion files");
  return files;
}

std::string match_real_name(const std::string& stem, const std::vector<std::string>& real_names) {
  std::string best;
  for (const std::string& r : real_names) {
    if (stem == r) return r;
    if (stem.size() > r.size() + 1 && stem.compare(0, r.size(), r) == 0 && stem[r.size()] == '.' &&
        r.size() > best.size())
      best = r;
  }
  return best;
}

}  // namespace dg
