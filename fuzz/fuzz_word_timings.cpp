// Word timings: the first byte picks the reader (Praat TextGrid or the words.tsv lines), the
// rest is the file. Words come back with finite times, start <= end.
#include <cmath>

#include "data/word_timings.hpp"
#include "fuzz_util.hpp"
#include "tensor/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const bool textgrid = data[0] & 1;
  const dgfuzz::InputFile in(data + 1, size - 1, textgrid ? ".TextGrid" : ".words.tsv");
  try {
    const auto words = dg::normalize_words(dg::read_word_timings(in.path(), "words"));
    for (const auto& w : words)
      if (!std::isfinite(w.start) || !std::isfinite(w.end) || w.end < w.start) __builtin_trap();
  } catch (const dg::Error&) {
  }
  return 0;
}
