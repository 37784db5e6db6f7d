// How close a transcript is to a reference: the word error rate of the word sequences (after
// normalize_words on both sides) and, for the words both contain at the same place of the
// alignment, how far apart their start times are. Used to judge automatic transcripts.
#pragma once
#include <cstdint>
#include <vector>

#include "data/word_timings.hpp"

DG_NAMESPACE_BEGIN

struct TranscriptScore {
  int64_t reference_words = 0, hypothesis_words = 0;
  int64_t hits = 0, substitutions = 0, deletions = 0, insertions = 0;
  std::vector<double> start_differences;  // |start_hyp − start_ref| (s) of each hit, in order

  // (S + D + I) / N; 0 for two empty transcripts, 1 per word for an empty reference.
  double word_error_rate() const;
  // Quantile q in [0, 1] of start_differences (linear interpolation); NaN without hits.
  double start_difference_quantile(double q) const;
};

// A minimum-edit alignment of the two normalised word sequences (ties broken towards hits,
// then substitutions).
TranscriptScore score_transcript(const std::vector<TimedWord>& reference, const std::vector<TimedWord>& hypothesis);

DG_NAMESPACE_END
