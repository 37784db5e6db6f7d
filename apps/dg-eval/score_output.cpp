#include "score_output.hpp"

#include <cmath>
#include <cstdio>

#include "jsonl.hpp"

namespace dg {

std::string format_score(const ScoreReport& r) {
  std::string out;
  char buf[160];
  for (const auto& [k, v] : r.figures) {
    std::snprintf(buf, sizeof buf, "%s=%.6g\n", k.c_str(), v);
    out += buf;
  }
  for (const auto& [k, v] : r.notes) out += k + "=" + v + "\n";
  return out;
}

std::string score_json(const ScoreReport& r) {
  JsonRecord rec;
  for (const auto& [k, v] : r.figures) rec.add(k, v);
  for (const auto& [k, v] : r.notes) rec.add(k, v);
  return rec.str() + "\n";
}

}  // namespace dg
