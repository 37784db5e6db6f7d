#include "tensor/memory_limit.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>

#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

namespace {

// "MemAvailable:   12345 kB" from /proc/meminfo, in bytes.
uint64_t system_available() {
  std::ifstream in("/proc/meminfo");
  for (std::string line; std::getline(in, line);) {
    std::istringstream fields(line);
    std::string key;
    uint64_t kib = 0;
    if (fields >> key >> kib && key == "MemAvailable:") return kib * 1024;
  }
  return UINT64_MAX;
}

uint64_t read_number(const std::string& path) {
  std::ifstream in(path);
  std::string s;
  if (!(in >> s) || s == "max") return UINT64_MAX;
  try {
    return std::stoull(s);
  } catch (const std::exception&) {
    return UINT64_MAX;
  }
}

// cgroup v2: memory.max - memory.current of this process's group.
uint64_t cgroup_available() {
  std::ifstream in("/proc/self/cgroup");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("0::", 0) != 0) continue;
    const std::string dir = "/sys/fs/cgroup" + line.substr(3);
    const uint64_t max = read_number(dir + "/memory.max");
    if (max == UINT64_MAX) return UINT64_MAX;
    const uint64_t current = read_number(dir + "/memory.current");
    return current == UINT64_MAX || current >= max ? 0 : max - current;
  }
  return UINT64_MAX;
}

std::string human(uint64_t bytes) {
  if (bytes == UINT64_MAX) return "more than 16 EiB";
  std::ostringstream os;
  os.precision(3);
  if (bytes >= (1ull << 30)) os << static_cast<double>(bytes) / (1ull << 30) << " GiB";
  else os << static_cast<double>(bytes) / (1ull << 20) << " MiB";
  return os.str();
}

}  // namespace

uint64_t available_memory_bytes() { return std::min(system_available(), cgroup_available()); }

uint64_t checked_bytes(uint64_t elements, uint64_t element_bytes) {
  if (element_bytes != 0 && elements > UINT64_MAX / element_bytes) return UINT64_MAX;
  return elements * element_bytes;
}

void check_fits_in_memory(uint64_t bytes, const std::string& what) {
  if (bytes < (64ull << 20)) return;  // small buffers: not worth reading /proc
  const uint64_t avail = available_memory_bytes();
  DG_CHECK(bytes <= avail, what, " needs ", human(bytes), " of memory but only ", human(avail),
           " is available (is a size in it wrong?)");
}

DG_NAMESPACE_END
