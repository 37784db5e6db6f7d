#include "score_output.hpp"

#include <cmath>
#include <cstdio>

#include "figures.hpp"
#include "jsonl.hpp"

namespace dg {

std::string format_score(const ScoreReport& r) {
  std::string out = format_figures(r.figures);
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
