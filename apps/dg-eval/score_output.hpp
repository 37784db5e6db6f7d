// The score table of `dg-eval --real/--generated` and `dg-eval sample-and-score`: key=value
// lines on stdout and the same as one JSON object.
#pragma once
#include <string>

#include "eval/score.hpp"

namespace dg {

std::string format_score(const ScoreReport& report);  // figures, then notes (key=text)
std::string score_json(const ScoreReport& report);    // {"key": number|null, ..., "note": "text"}

}  // namespace dg
