// dg-prepare words SPEECH -o SPEECH.words.tsv: the automatic transcript of one speech file
// (PocketSphinx, US English), in the "start end word" format every program reads as --words or
// beside a take. Also transcribe_takes_without_words(), behind `dg-prepare DIR --transcribe`.
#include <cxxopts.hpp>
#include <algorithm>
#include <cstdio>
#include <ctime>
#include <filesystem>

#include "cli.hpp"
#include "progress.hpp"
#include "tensor/error.hpp"
#include "transcript_flags.hpp"
#include "words.hpp"

namespace dg::prepare {

namespace fs = std::filesystem;

std::string transcribe_takes_without_words(std::vector<ClipSource>& sources, const std::string& output,
                                           const TranscriberOptions& options) {
  fs::path dir = fs::path(output);
  dir.replace_extension(".words");
  std::vector<ClipSource*> todo;
  int64_t reused = 0;
  for (ClipSource& s : sources) {
    if (!s.words.empty()) continue;
    DG_CHECK(!s.from_release, "--transcribe works on folders of trimmed takes; for the release, give --transcripts");
    const fs::path tsv = dir / (s.name + ".words.tsv");
    if (fs::is_regular_file(tsv)) s.words = tsv.string(), ++reused;  // an earlier run's, perhaps corrected
    else todo.push_back(&s);
  }
  if (reused > 0)
    std::printf("dg-prepare: %lld takes use the transcripts already in %s (delete them to transcribe again)\n",
                static_cast<long long>(reused), dir.c_str());
  if (todo.empty()) return dir.string();
  fs::create_directories(dir);
  Transcriber transcriber(options);
  std::printf("dg-prepare: transcribing %zu takes without a transcript into %s\n", todo.size(), dir.c_str());
  Progress bar("transcribing", static_cast<int64_t>(todo.size()), 0, 10);
  const std::clock_t cpu0 = std::clock();
  double speech_s = 0;
  for (size_t k = 0; k < todo.size(); ++k) {
    ClipSource& s = *todo[k];
    double seconds = 0;
    try {
      const std::vector<TimedWord> words =
          transcribe_file(transcriber, s.wav, [&](double, double total) { seconds = total; });
      const std::string tsv = (dir / (s.name + ".words.tsv")).string();
      write_transcript(tsv, words, s.wav, transcriber);
      s.words = tsv;
    } catch (const Error& e) {
      // The take stays without words; the build reports (or, with --strict, stops at) it.
      bar.message("dg-prepare: could not transcribe " + s.name + ": " + e.what());
    }
    speech_s += seconds;
    const double cpu = double(std::clock() - cpu0) / CLOCKS_PER_SEC;
    char fields[96];
    std::snprintf(fields, sizeof fields, "%.0f s of speech, %.2f s CPU per s", speech_s, cpu / std::max(speech_s, 1e-9));
    bar.update(static_cast<int64_t>(k + 1), fields);
  }
  bar.finish();
  return dir.string();
}

namespace {

int run(int argc, char** argv) {
  cxxopts::Options opts("dg-prepare words",
                        "automatic transcript of one speech file (PocketSphinx, US English) as 'start end word' lines");
  opts.add_options()
    ("input", "speech file (wav, flac, ogg, ...; any rate, mono or stereo)", cxxopts::value<std::string>())
    ("o,output", "output .words.tsv", cxxopts::value<std::string>())
    ("no-progress", "no progress line on long speech");
  add_transcript_flags(opts);
  opts.parse_positional({"input"});
  const auto args = cli::parse(opts, argc, argv, {"SPEECH -o SPEECH.words.tsv [options]",
                                                  {"dg-prepare words speech.wav -o speech.words.tsv"}, ""});
  DG_CHECK(args.count("input"), "no speech file (see --help)");
  DG_CHECK(args.count("output"), "no output file: give -o SPEECH.words.tsv");
  const std::string in = args["input"].as<std::string>(), out = args["output"].as<std::string>();
  DG_CHECK(fs::is_regular_file(in), "'", in, "': no such speech file");
  Transcriber transcriber(read_transcript_flags(args));
  const std::clock_t cpu0 = std::clock();
  const std::vector<TimedWord> words = transcribe_speech_file(transcriber, in, !args.count("no-progress"));
  const double cpu = double(std::clock() - cpu0) / CLOCKS_PER_SEC;
  write_transcript(out, words, in, transcriber);
  std::printf("%s: %zu words -> %s (%.1f s CPU)\n", in.c_str(), words.size(), out.c_str(), cpu);
  return 0;
}

cli::Register reg("words", "automatic transcript of one speech file (PocketSphinx): SPEECH -o SPEECH.words.tsv", run);

}  // namespace
}  // namespace dg::prepare
