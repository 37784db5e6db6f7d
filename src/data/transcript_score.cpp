#include "data/transcript_score.hpp"

#include <algorithm>
#include <cmath>

DG_NAMESPACE_BEGIN

double TranscriptScore::word_error_rate() const {
  const int64_t errors = substitutions + deletions + insertions;
  if (reference_words == 0) return errors == 0 ? 0.0 : double(errors);
  return double(errors) / double(reference_words);
}

double TranscriptScore::start_difference_quantile(double q) const {
  if (start_differences.empty()) return NAN;
  std::vector<double> v = start_differences;
  std::sort(v.begin(), v.end());
  const double pos = std::clamp(q, 0.0, 1.0) * double(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos)), hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - double(lo)) * (v[hi] - v[lo]);
}

TranscriptScore score_transcript(const std::vector<TimedWord>& reference_raw, const std::vector<TimedWord>& hypothesis_raw) {
  const std::vector<TimedWord> ref = normalize_words(reference_raw), hyp = normalize_words(hypothesis_raw);
  const size_t n = ref.size(), m = hyp.size();
  // cost(i, j): edits turning ref[0, i) into hyp[0, j); (n+1, m+1) row-major.
  std::vector<int64_t> cost((n + 1) * (m + 1));
  auto at = [&](size_t i, size_t j) -> int64_t& { return cost[i * (m + 1) + j]; };
  for (size_t i = 0; i <= n; ++i) at(i, 0) = static_cast<int64_t>(i);
  for (size_t j = 0; j <= m; ++j) at(0, j) = static_cast<int64_t>(j);
  for (size_t i = 1; i <= n; ++i)
    for (size_t j = 1; j <= m; ++j)
      at(i, j) = std::min({at(i - 1, j - 1) + (ref[i - 1].text == hyp[j - 1].text ? 0 : 1), at(i - 1, j) + 1,
                           at(i, j - 1) + 1});
  TranscriptScore s;
  s.reference_words = static_cast<int64_t>(n);
  s.hypothesis_words = static_cast<int64_t>(m);
  size_t i = n, j = m;
  while (i > 0 || j > 0) {
    if (i > 0 && j > 0 && at(i, j) == at(i - 1, j - 1) + (ref[i - 1].text == hyp[j - 1].text ? 0 : 1)) {
      if (ref[i - 1].text == hyp[j - 1].text) {
        ++s.hits;
        s.start_differences.push_back(std::fabs(hyp[j - 1].start - ref[i - 1].start));
      } else {
        ++s.substitutions;
      }
      --i, --j;
    } else if (i > 0 && at(i, j) == at(i - 1, j) + 1) {
      ++s.deletions, --i;
    } else {
      ++s.insertions, --j;
    }
  }
  std::reverse(s.start_differences.begin(), s.start_differences.end());
  return s;
}

DG_NAMESPACE_END
