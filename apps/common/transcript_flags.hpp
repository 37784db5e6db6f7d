// The automatic transcript as the programs offer it (dg-prepare words / --transcribe, dg-sample
// --transcribe): the flags that locate PocketSphinx's model and tune its decoder, and one way to
// transcribe a file with progress on long speech and write the .words.tsv a user can correct.
#pragma once
#include <cxxopts.hpp>
#include <string>
#include <vector>

#include "data/transcribe.hpp"

namespace dg {

// --asr-model, --asr-dict, --asr-lm, --asr-set, --asr-max-piece (group "transcript").
void add_transcript_flags(cxxopts::Options& opts);
TranscriberOptions read_transcript_flags(const cxxopts::ParseResult& args);

// The words of one speech file (any rate or channel count); a progress line on stderr for
// speech longer than a minute when `progress` is on.
std::vector<TimedWord> transcribe_speech_file(Transcriber& transcriber, const std::string& path, bool progress);

// Writes the words as a .words.tsv (atomically), headed by comments saying where they came from.
void write_transcript(const std::string& path, const std::vector<TimedWord>& words, const std::string& speech_path,
                      const Transcriber& transcriber);

}  // namespace dg
