// dg-bench transcribe: the automatic transcript's speed (real-time factor, CPU and wall), its
// memory, and its accuracy where a reference exists (word error rate, word-start differences);
// with --compare, its agreement with a second decoder setting (wider beams, shorter pieces),
// which tells how stable the words are where no reference exists. There is no PyTorch reference
// for speech recognition.
#include <cxxopts.hpp>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>

#include "bench_util.hpp"
#include "cli.hpp"
#include "data/speech_input.hpp"
#include "data/transcribe.hpp"
#include "data/transcript_score.hpp"
#include "tensor/error.hpp"
#include "tensor/timing.hpp"

namespace {

using namespace dg;

const std::string kFixtures = std::string(DG_SOURCE_DIR) + "/../shared/fixtures";

struct Run {
  std::vector<TimedWord> words;
  double cpu_s = 0, wall_s = 0, load_s = 0;
};

Run decode(const TranscriberOptions& o, const Audio& speech) {
  Run r;
  auto t0 = std::chrono::steady_clock::now();
  Transcriber t(o);
  r.load_s = seconds_since(t0);
  const std::clock_t c0 = std::clock();
  t0 = std::chrono::steady_clock::now();
  r.words = t.transcribe(speech);
  r.wall_s = seconds_since(t0);
  r.cpu_s = double(std::clock() - c0) / CLOCKS_PER_SEC;
  return r;
}

void print_words(const char* label, const std::vector<TimedWord>& words) {
  std::printf("%s:", label);
  for (const TimedWord& w : words) std::printf(" %s", w.text.c_str());
  std::printf("\n");
}

int run(int argc, char** argv) {
  cxxopts::Options opts("dg-bench transcribe", "speed and accuracy of the automatic transcript (PocketSphinx)");
  opts.add_options()
    ("audio", "speech file (default: the speech fixture)", cxxopts::value<std::string>())
    ("reference", "reference word timings (default: the fixture's, with the default audio)", cxxopts::value<std::string>())
    ("seconds", "use only the first N seconds", cxxopts::value<double>())
    ("compare", "decode again with wider beams and 10 s pieces and report the agreement")
    ("words", "print the transcripts");
  const auto args = dg::cli::parse(opts, argc, argv,
                                   {"[options]", {"dg-bench transcribe --audio take.wav --seconds 20 --compare --words"}, ""});
  const bool default_audio = !args.count("audio");
  const std::string audio = default_audio ? kFixtures + "/speech/tts.wav" : args["audio"].as<std::string>();
  std::string reference = args.count("reference") ? args["reference"].as<std::string>() : "";
  if (default_audio && reference.empty()) reference = kFixtures + "/speech/tts_words.tsv";
  DG_CHECK(std::filesystem::exists(audio), "'", audio, "': no such speech file (give --audio)");

  Audio speech = prepare_speech(audio);
  if (args.count("seconds"))
    speech.samples.resize(std::min(speech.samples.size(), static_cast<size_t>(args["seconds"].as<double>() * speech.rate)));
  const double seconds = speech.seconds();
  std::printf("dg-bench transcribe: %s, %.2f s of speech (one thread: PocketSphinx decodes serially)\n", audio.c_str(), seconds);

  const TranscriberOptions base;
  const Run a = decode(base, speech);
  if (args.count("words")) print_words("words", a.words);
  std::printf("words=%zu\nmodel_load_s=%.3f\ncpu_s=%.3f\nwall_s=%.3f\nrtf=%.3f\nrtf_wall=%.3f\npeak_rss_mib=%.1f\n",
              a.words.size(), a.load_s, a.cpu_s, a.wall_s, a.cpu_s / seconds, a.wall_s / seconds, bench::peak_rss_mib());
  if (!reference.empty()) {
    const TranscriptScore s = score_transcript(read_word_timings(reference), a.words);
    std::printf("reference=%s\nwer=%.3f\nhits=%lld\nsubstitutions=%lld\ndeletions=%lld\ninsertions=%lld\n"
                "start_diff_median_s=%.3f\nstart_diff_p90_s=%.3f\n",
                reference.c_str(), s.word_error_rate(), (long long)s.hits, (long long)s.substitutions,
                (long long)s.deletions, (long long)s.insertions, s.start_difference_quantile(0.5),
                s.start_difference_quantile(0.9));
  }
  if (args.count("compare")) {
    TranscriberOptions wide = base;
    wide.decoder_args = {{"-beam", "1e-80"}, {"-wbeam", "1e-60"}, {"-pbeam", "1e-80"}};
    TranscriberOptions short_pieces = base;
    short_pieces.pieces.max_piece_s = 10;
    short_pieces.pieces.max_merge_gap_s = 0;
    for (const auto& [name, o] : {std::pair{"wide_beams", wide}, std::pair{"short_pieces", short_pieces}}) {
      const Run b = decode(o, speech);
      if (args.count("words")) print_words(name, b.words);
      const TranscriptScore s = score_transcript(a.words, b.words);
      std::printf("%s_words=%zu\n%s_disagreement_wer=%.3f\n%s_start_diff_median_s=%.3f\n%s_start_diff_p90_s=%.3f\n"
                  "%s_rtf=%.3f\n",
                  name, b.words.size(), name, s.word_error_rate(), name, s.start_difference_quantile(0.5), name,
                  s.start_difference_quantile(0.9), name, b.cpu_s / seconds);
    }
  }
  return 0;
}

cli::Register reg("transcribe", "automatic transcript: real-time factor, word error rate, timing", run);

}  // namespace
