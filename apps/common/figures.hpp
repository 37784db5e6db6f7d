// Named figures (metrics) as the programs print them: "key=value" lines, and JSON members.
#pragma once
#include <string>
#include <utility>
#include <vector>

namespace dg {

using Figures = std::vector<std::pair<std::string, double>>;

// One "key=value" line per figure (%.6g).
std::string format_figures(const Figures& figures);
// `"key": value, ` per figure (%.9g, non-finite values as null), for a JSON object's body.
std::string figures_json_members(const Figures& figures);

}  // namespace dg
