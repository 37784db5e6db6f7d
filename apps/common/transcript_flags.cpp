#include "transcript_flags.hpp"

#include <memory>

#include "progress.hpp"
#include "tensor/error.hpp"

namespace dg {

void add_transcript_flags(cxxopts::Options& opts) {
  opts.add_options("transcript")
    ("asr-model", "PocketSphinx acoustic model folder (default: the installed pocketsphinx-en-us)",
     cxxopts::value<std::string>())
    ("asr-dict", "pronunciation dictionary (default: cmudict-en-us.dict of pocketsphinx-en-us)",
     cxxopts::value<std::string>())
    ("asr-lm", "language model (default: en-us.lm.bin of pocketsphinx-en-us)", cxxopts::value<std::string>())
    ("asr-set", "decoder settings NAME=VALUE,... as PocketSphinx names them (e.g. -beam=1e-60,-lw=8)",
     cxxopts::value<std::vector<std::string>>())
    ("asr-max-piece", "longest piece of speech decoded at once (s); pieces are cut at pauses",
     cxxopts::value<double>()->default_value("20"));
}

TranscriberOptions read_transcript_flags(const cxxopts::ParseResult& args) {
  TranscriberOptions o;
  auto path = [&](const char* flag) { return args.count(flag) ? args[flag].as<std::string>() : std::string(); };
  o.model.acoustic_model = path("asr-model");
  o.model.dictionary = path("asr-dict");
  o.model.language_model = path("asr-lm");
  if (args.count("asr-set"))
    for (const std::string& kv : args["asr-set"].as<std::vector<std::string>>()) {
      const size_t eq = kv.find('=');
      DG_CHECK(eq != std::string::npos && eq > 0 && eq + 1 < kv.size(), "--asr-set: expected NAME=VALUE, got '", kv, "'");
      o.decoder_args.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
    }
  o.pieces.max_piece_s = args["asr-max-piece"].as<double>();
  DG_CHECK(o.pieces.max_piece_s >= 1 && o.pieces.max_piece_s <= 600, "--asr-max-piece must be in [1, 600] s, got ",
           o.pieces.max_piece_s);
  return o;
}

std::vector<TimedWord> transcribe_speech_file(Transcriber& transcriber, const std::string& path, bool progress) {
  std::unique_ptr<Progress> bar;
  const std::vector<TimedWord> words = transcribe_file(transcriber, path, [&](double done_s, double total_s) {
    if (!progress || total_s < 60) return;
    if (!bar) bar = std::make_unique<Progress>("transcribing " + path, static_cast<int64_t>(total_s), 0, 60);
    bar->update(static_cast<int64_t>(done_s), "s of speech");
  });
  if (bar) bar->finish();
  return words;
}

void write_transcript(const std::string& path, const std::vector<TimedWord>& words, const std::string& speech_path,
                      const Transcriber& transcriber) {
  write_word_lines(path, words,
                   {"automatic transcript of " + speech_path + " (PocketSphinx, " + transcriber.model().acoustic_model + ")",
                    "start end word (seconds); correct it freely: dg-prepare and dg-sample read it as it is"});
}

}  // namespace dg
