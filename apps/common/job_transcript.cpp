#include "job_transcript.hpp"

#include <cstdio>
#include <filesystem>

#include "tensor/error.hpp"
#include "transcript_flags.hpp"

namespace dg {

JobTranscriber::JobTranscriber(TranscriberOptions options, bool requested, bool progress, bool have_word_vectors)
    : options_(std::move(options)), requested_(requested), progress_(progress), have_word_vectors_(have_word_vectors) {}

JobTranscriber::~JobTranscriber() = default;

std::string JobTranscriber::words_for(const SamplingModel& model, const SampleJob& job) {
  if (!job.words.empty()) return job.words;
  if (!model.config().has_text()) {
    if (requested_)
      std::fprintf(stderr, "dg-sample: note: %s has no text input; --transcribe is not needed\n", model.path.c_str());
    return "";
  }
  if (!have_word_vectors_) {
    DG_CHECK(!requested_, "--transcribe: give --word-vectors too (", model.path, " takes the words as fastText vectors)");
    return "";
  }
  if (is_feature_file(job.audio)) {
    DG_CHECK(!requested_, "--transcribe needs the speech as a sound file, not the features in ", job.audio);
    return "";
  }
  if (!requested_ && !transcriber_ && !pocketsphinx_model_available()) {
    std::fprintf(stderr, "dg-sample: note: no --words, and no PocketSphinx model to transcribe %s with "
                 "(install Debian's pocketsphinx-en-us)\n", job.audio.c_str());
    return "";
  }
  if (!transcriber_) transcriber_ = std::make_unique<Transcriber>(options_);
  const std::vector<TimedWord> words = transcribe_speech_file(*transcriber_, job.audio, progress_);
  const std::string tsv = std::filesystem::path(job.out).replace_extension(".words.tsv").string();
  write_transcript(tsv, words, job.audio, *transcriber_);
  std::fprintf(stderr, "dg-sample: note: %s%s: %zu words from PocketSphinx -> %s (check it; pass a corrected one with --words)\n",
               requested_ ? "transcribed " : "no --words for a text model, so transcribed ", job.audio.c_str(),
               words.size(), tsv.c_str());
  return tsv;
}

}  // namespace dg
