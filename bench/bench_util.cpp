#include "bench_util.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>

#ifndef DG_SOURCE_DIR
#define DG_SOURCE_DIR "."
#endif

namespace dg::bench {

double time_per_call(const std::function<void()>& fn, double min_seconds, int reps) {
  using clock = std::chrono::steady_clock;
  fn();  // warm-up: page faults, lazy initialisation
  const auto t0 = clock::now();
  fn();
  const double once = std::chrono::duration<double>(clock::now() - t0).count();
  const int inner = std::max(1, static_cast<int>(min_seconds / reps / std::max(once, 1e-9)));
  std::vector<double> times;
  for (int r = 0; r < reps; ++r) {
    const auto s = clock::now();
    for (int i = 0; i < inner; ++i) fn();
    times.push_back(std::chrono::duration<double>(clock::now() - s).count() / inner);
  }
  std::sort(times.begin(), times.end());
  return times[times.size() / 2];
}

double peak_rss_mib() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return NAN;
}

namespace {
std::string capture(const std::string& cmd) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return out;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  return pclose(p) == 0 ? out : std::string();
}
}  // namespace

std::string run_self(const std::string& args) {
  std::error_code ec;
  const std::string self = std::filesystem::read_symlink("/proc/self/exe", ec).string();
  if (ec || self.empty()) return "";
  return capture("'" + self + "' " + args + " 2>/dev/null");
}

void add_no_torch_option(cxxopts::Options& opts) { opts.add_options()("no-torch", "skip the PyTorch reference"); }

bool torch_available() {
  static const bool ok = !capture("/usr/bin/python3 -c 'import torch; print(1)' 2>/dev/null").empty();
  return ok;
}

std::string run_reference(const std::string& script, const std::string& args) {
  if (!torch_available()) return "";
  // OPENBLAS_CORETYPE / OPENBLAS_L2_SIZE are set on some machines to work around old OpenBLAS
  // bugs; they force slower kernels, so the reference runs without them (this command only).
  return capture("env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE OMP_WAIT_POLICY=PASSIVE /usr/bin/python3 " + std::string(DG_SOURCE_DIR) + "/bench/reference/" +
                 script + " " + args + " 2>/dev/null");
}

double parse_value(const std::string& text, const std::string& key) {
  std::smatch m;
  if (std::regex_search(text, m, std::regex("(^|\\n)" + key + "=([-+0-9.eE]+|nan|inf)"))) return std::stod(m[2]);
  return NAN;
}

}  // namespace dg::bench
