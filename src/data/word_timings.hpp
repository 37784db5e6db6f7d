// Word timings for the text condition: Montreal Forced Aligner TextGrids (Praat's long and short
// text formats, UTF-8 or UTF-16, the "words" tier) and plain "start end word" lines (as
// DiffuseStyleGesture's TTS pipeline writes them), plus the normalisation applied before the
// word-vector lookup: lower-casing and the expansion of common English contractions.
#pragma once
#include <string>
#include <vector>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

struct TimedWord {
  double start = 0, end = 0;  // seconds
  std::string text;
};

// The intervals of tier `tier` with non-empty text, in file order. A file that is not a
// TextGrid, lacks the tier, or has start > end is a dg::Error naming the file.
std::vector<TimedWord> read_textgrid(const std::string& path, const std::string& tier = "words");

// "start end word" per line (spaces or tabs; the word may contain spaces); '#' comments and
// blank lines skipped; errors name the file and line.
std::vector<TimedWord> read_word_lines(const std::string& path);

// What read_word_lines reads: "start<TAB>end<TAB>word" per line, times in seconds to the
// millisecond, after a '#' line per entry of `comments`; written atomically.
void write_word_lines(const std::string& path, const std::vector<TimedWord>& words,
                      const std::vector<std::string>& comments = {});

// By extension: .TextGrid / .textgrid → read_textgrid, anything else → read_word_lines.
std::vector<TimedWord> read_word_timings(const std::string& path, const std::string& tier = "words");

// Lower-cases (ASCII), maps curly apostrophes to ', strips punctuation at the ends, drops
// aligner silence marks (sil, sp, spn, <eps>, <unk>) and expands contractions ("don't" → "do
// not", "we're" → "we are", "it's" → "it is"): a word that expands into k words shares its
// interval evenly among them.
std::vector<TimedWord> normalize_words(const std::vector<TimedWord>& words);

// The expansion of one lower-cased word (itself when it is no known contraction).
std::vector<std::string> expand_contraction(const std::string& lower_word);

DG_NAMESPACE_END
