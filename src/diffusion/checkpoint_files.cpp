#include "diffusion/checkpoint_files.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

namespace fs = std::filesystem;

namespace {
constexpr const char* kPrefix = "ckpt-";
constexpr const char* kSuffix = ".h5";

// The step of a checkpoint file name, or −1 for any other name.
int64_t step_of(const std::string& name) {
  const std::string prefix = kPrefix, suffix = kSuffix;
  if (name.size() <= prefix.size() + suffix.size() || name.rfind(prefix, 0) != 0 ||
      name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
    return -1;
  const std::string digits = name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
  if (digits.empty() || digits.size() > 18 || !std::all_of(digits.begin(), digits.end(), ::isdigit)) return -1;
  return std::stoll(digits);
}
}  // namespace

std::string checkpoint_file_name(int64_t step) {
  DG_CHECK(step >= 0, "checkpoint step must be >= 0, got ", step);
  char buf[48];
  std::snprintf(buf, sizeof buf, "%s%08lld%s", kPrefix, static_cast<long long>(step), kSuffix);
  return buf;
}

std::vector<CheckpointFile> list_checkpoints(const std::string& dir) {
  std::vector<CheckpointFile> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    const int64_t step = step_of(entry.path().filename().string());
    if (step >= 0) out.push_back({step, entry.path().string()});
  }
  std::sort(out.begin(), out.end(), [](const CheckpointFile& a, const CheckpointFile& b) { return a.step < b.step; });
  return out;
}

std::string latest_checkpoint(const std::string& dir) {
  const auto all = list_checkpoints(dir);
  return all.empty() ? std::string() : all.back().path;
}

std::vector<std::string> prune_checkpoints(const std::string& dir, int64_t keep_last, int64_t up_to_step) {
  DG_CHECK(keep_last >= 1, "keep_last must be at least 1, got ", keep_last);
  auto all = list_checkpoints(dir);
  all.erase(std::remove_if(all.begin(), all.end(), [&](const CheckpointFile& c) { return c.step > up_to_step; }),
            all.end());
  std::vector<std::string> removed;
  for (size_t i = 0; i + static_cast<size_t>(keep_last) < all.size(); ++i) {
    std::error_code ec;
    fs::remove(all[i].path, ec);
    DG_CHECK(!ec, all[i].path, ": cannot remove old checkpoint: ", ec.message());
    removed.push_back(all[i].path);
  }
  return removed;
}

DG_NAMESPACE_END
