// dg-sample's transcript for a job without --words: PocketSphinx, on request (--transcribe) or
// automatically, with a notice, for a model with text input. The words are written beside the
// BVH as <out stem>.words.tsv, so they can be checked, corrected and passed back with --words.
#pragma once
#include <memory>
#include <string>

#include "data/transcribe.hpp"
#include "sample_job.hpp"

namespace dg {

class JobTranscriber {
 public:
  // requested: --transcribe was given (then a missing model, a feature-file input or missing
  // word vectors is an error). Without word vectors the words could not be used, so nothing
  // is transcribed automatically.
  JobTranscriber(TranscriberOptions options, bool requested, bool progress, bool have_word_vectors);
  ~JobTranscriber();

  // The words file the job should use: its own --words, a fresh transcript, or "" (none).
  std::string words_for(const SamplingModel& model, const SampleJob& job);

 private:
  TranscriberOptions options_;
  bool requested_, progress_, have_word_vectors_;
  std::unique_ptr<Transcriber> transcriber_;  // loaded at the first job that needs it
};

}  // namespace dg
