#include "figures.hpp"

#include <cmath>
#include <cstdio>

#include "jsonl.hpp"

namespace dg {

std::string format_figures(const Figures& figures) {
  std::string out;
  char buf[64];
  for (const auto& [k, v] : figures) {
    std::snprintf(buf, sizeof buf, "%.6g", v);
    out += k + "=" + buf + "\n";
  }
  return out;
}

std::string figures_json_members(const Figures& figures) {
  std::string out;
  char buf[64];
  for (const auto& [k, v] : figures) {
    if (std::isfinite(v))
      std::snprintf(buf, sizeof buf, "%.9g", v);
    else
      std::snprintf(buf, sizeof buf, "null");
    out += json_escape(k) + ": " + buf + ", ";
  }
  return out;
}

}  // namespace dg
