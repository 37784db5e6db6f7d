// dg-prepare DIR --transcribe: automatic transcripts for the takes that have none.
#pragma once
#include <string>
#include <vector>

#include "data/clip_sources.hpp"
#include "data/transcribe.hpp"

namespace dg::prepare {

// Transcribes each trimmed take without a transcript into <output minus extension>.words/
// <clip>.words.tsv and points the take at it. A transcript already there (an earlier run's,
// perhaps corrected by hand) is used as it is. Returns that folder.
std::string transcribe_takes_without_words(std::vector<ClipSource>& sources, const std::string& output,
                                           const TranscriberOptions& options);

}  // namespace dg::prepare
