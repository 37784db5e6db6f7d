// Automatic transcripts: 16 kHz mono speech -> timed words, with PocketSphinx (Debian's
// libpocketsphinx, the 5-prealpha API) and the US-English acoustic model, pronunciation
// dictionary and trigram language model of Debian's pocketsphinx-en-us.
//
// Long input is decoded in utterance-sized pieces cut at its pauses (data/speech_pieces.hpp):
// one piece in the decoder at a time, so memory and latency stay bounded on an hour of speech,
// and audio without speech is never decoded. Word times are absolute (seconds from the start of
// the input) on the decoder's 10 ms frame grid. Silence (<s>, </s>, <sil>) and fillers
// ([NOISE], [SPEECH], ++...++) are not words; alternative pronunciations ("read(2)") give the
// plain word. Words are lower case, as the dictionary spells them.
#pragma once
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "data/audio_io.hpp"
#include "data/speech_pieces.hpp"
#include "data/word_timings.hpp"

DG_NAMESPACE_BEGIN

struct PocketSphinxModel {
  std::string acoustic_model;  // folder with mdef, means, variances, ... (-hmm)
  std::string dictionary;      // pronunciations (-dict)
  std::string language_model;  // ARPA or binary trigram model (-lm)
};

struct TranscriberOptions {
  // Each path left empty is found in the installed pocketsphinx-en-us (see find_pocketsphinx_model).
  PocketSphinxModel model;
  // Further decoder settings as PocketSphinx names them: {"-beam", "1e-60"}, {"-lw", "8"}.
  std::vector<std::pair<std::string, std::string>> decoder_args;
  SpeechPieceOptions pieces;
};

// The model folders searched, in order: $DG_POCKETSPHINX_MODEL_DIR, the package's model folder
// as pkg-config reported it at build time, /usr/share/pocketsphinx/model and
// /usr/local/share/pocketsphinx/model; in each, en-us/en-us, en-us/cmudict-en-us.dict and
// en-us/en-us.lm.bin. Paths given in `given` are kept (and must exist). A missing model is a
// dg::Error that says what is missing and how to install or point to it.
PocketSphinxModel find_pocketsphinx_model(const PocketSphinxModel& given = {});

// Whether find_pocketsphinx_model({}) would succeed.
bool pocketsphinx_model_available();

// Called after each decoded piece with the seconds of input covered so far and in total.
using TranscribeProgress = std::function<void(double done_s, double total_s)>;

class Transcriber {
 public:
  // Loads the model (about a second); bad paths or settings are dg::Errors naming them.
  explicit Transcriber(const TranscriberOptions& options = {});
  ~Transcriber();
  Transcriber(const Transcriber&) = delete;
  Transcriber& operator=(const Transcriber&) = delete;

  // `speech` must be mono at 16 kHz (the model's rate; prepare_speech gives it). Silence gives
  // no words.
  std::vector<TimedWord> transcribe(const Audio& speech, const TranscribeProgress& progress = {});

  const PocketSphinxModel& model() const { return model_; }

 private:
  // The words of one piece, `offset_s` added to their times.
  void decode_piece(const float* samples, int64_t n, double offset_s, std::vector<TimedWord>& out);

  struct Decoder;
  std::unique_ptr<Decoder> decoder_;
  PocketSphinxModel model_;
  SpeechPieceOptions pieces_;
};

// A speech file through the project's speech path (prepare_speech: any rate and channel count,
// resampled with soxr to 16 kHz mono) and then the transcriber.
std::vector<TimedWord> transcribe_file(Transcriber& transcriber, const std::string& path,
                                       const TranscribeProgress& progress = {});

DG_NAMESPACE_END
