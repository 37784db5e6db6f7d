// Automatic transcripts in the programs: dg-prepare words, dg-prepare DIR --transcribe and
// dg-sample without --words. Skips when the speech fixture or Debian's PocketSphinx model is absent.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "data/dataset_file.hpp"
#include "data/transcribe.hpp"
#include "data/word_timings.hpp"
#include "run_program.hpp"
#include "sample_fixture.hpp"
#include "tensor/h5.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kSpeech = std::string(DG_FIXTURES_DIR) + "/speech/tts.wav";

bool cannot_transcribe() {
  if (!fs::exists(kSpeech)) {
    WARN("fixture " << kSpeech << " not found: skipping");
    return true;
  }
  if (!dg::pocketsphinx_model_available()) {
    WARN("PocketSphinx's US-English model (Debian's pocketsphinx-en-us) not found: skipping");
    return true;
  }
  return false;
}

std::string words_of(const std::string& tsv) {
  std::string s;
  for (const dg::TimedWord& w : dg::read_word_timings(tsv)) s += w.text + " ";
  return s;
}

}  // namespace

TEST_CASE("dg-prepare words transcribes one file, and bad input exits non-zero", "[asr]") {
  if (cannot_transcribe()) return;
  const fs::path d = dgtest::scratch_dir("prepare_words");
  const std::string out = (d / "tts.words.tsv").string();
  auto r = dgtest::run_program("dg-prepare", "words " + kSpeech + " -o " + out);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(r.output.find("30 words") != std::string::npos);
  CHECK(words_of(out).rfind("nice to meet you all this is", 0) == 0);
  r = dgtest::run_program("dg-prepare", "words " + (d / "missing.wav").string() + " -o " + out);
  CHECK(r.exit_code != 0);
  CHECK(r.output.find("missing.wav") != std::string::npos);
  r = dgtest::run_program("dg-prepare", "words " + kSpeech + " -o " + (d / "x.tsv").string() + " --asr-dict /no/such.dict");
  CHECK(r.exit_code != 0);
  CHECK(r.output.find("/no/such.dict") != std::string::npos);
  CHECK(!fs::exists(d / "x.tsv"));
}

TEST_CASE("dg-prepare DIR --transcribe writes the transcripts it used beside the output", "[asr]") {
  if (cannot_transcribe()) return;
  const fs::path d = dgtest::scratch_dir("prepare_transcribe");
  auto r = dgtest::run_program("dg-prepare", "--synthetic " + (d / "syn").string() +
                                                 " --train-takes 1 --valid-takes 0 --seconds 9.3");
  REQUIRE(r.exit_code == 0);
  // Two takes: one with the fixture's speech and no transcript, one keeping its own.
  const fs::path train = d / "syn" / "train";
  for (const auto& e : fs::directory_iterator(train)) {
    const std::string stem = e.path().stem().string();
    if (stem.rfind("001_Happy_0", 0) != 0 && stem.rfind("021_Sad_0", 0) != 0) fs::remove(e.path());
  }
  fs::remove(train / "001_Happy_0.words.tsv");
  fs::copy_file(kSpeech, train / "001_Happy_0.wav", fs::copy_options::overwrite_existing);
  { std::ofstream(d / "v.vec") << "3 4\nnice 1 0 0 0\nmeet 0 1 0 0\nchallenge 0 0 1 0\n"; }
  const std::string args = (d / "syn").string() + " --transcribe --word-vectors " + (d / "v.vec").string() +
                           " -o " + (d / "data.h5").string();
  r = dgtest::run_program("dg-prepare", args);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const fs::path tsv = d / "data.words" / "001_Happy_0.words.tsv";
  REQUIRE(fs::exists(tsv));
  CHECK(!fs::exists(d / "data.words" / "021_Sad_0.words.tsv"));  // it had its own
  CHECK(words_of(tsv.string()).find("challenge") != std::string::npos);
  {
    dg::H5File f((d / "data.h5").string(), dg::H5File::Mode::Read);
    const dg::DatasetInfo info = dg::read_dataset_info(f);
    CHECK(info.clip_names.size() == 2);
    CHECK(info.header.text_dim == 4);
  }
  // A corrected transcript is used as it is on the next run.
  { std::ofstream(tsv) << "0.1 0.4 nice\n"; }
  r = dgtest::run_program("dg-prepare", args);
  REQUIRE(r.exit_code == 0);
  CHECK(r.output.find("use the transcripts already in") != std::string::npos);
  CHECK(words_of(tsv.string()) == "nice ");
}

TEST_CASE("dg-sample transcribes speech for a text model given no --words", "[asr]") {
  if (cannot_transcribe()) return;
  const fs::path d = dgtest::scratch_dir("sample_transcribe");
  const std::string text_ck = (d / "text.h5").string(), plain_ck = (d / "plain.h5").string();
  dgtest::write_sampling_checkpoint(text_ck, true, 5, 4);
  dgtest::write_sampling_checkpoint(plain_ck);
  { std::ofstream(d / "v.vec") << "2 4\nnice 1 0 0.5 0\nmeet 0 -1 0 2\n"; }
  const std::string fast = " --emotion Happy --sampler ddim --steps 2 --threads 2 --no-progress";
  auto r = dgtest::run_program("dg-sample", "--checkpoint " + text_ck + " --audio " + kSpeech + " --word-vectors " +
                                                (d / "v.vec").string() + " --out " + (d / "a.bvh").string() + fast);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(r.output.find("no --words for a text model, so transcribed") != std::string::npos);
  REQUIRE(fs::exists(d / "a.words.tsv"));
  CHECK(words_of((d / "a.words.tsv").string()).rfind("nice to meet", 0) == 0);
  // A model without text needs no transcript; features in place of a sound file cannot be transcribed.
  r = dgtest::run_program("dg-sample", "--checkpoint " + plain_ck + " --audio " + kSpeech + " --transcribe --out " +
                                           (d / "b.bvh").string() + fast);
  CHECK(r.exit_code == 0);
  CHECK(r.output.find("--transcribe is not needed") != std::string::npos);
  CHECK(!fs::exists(d / "b.words.tsv"));
  r = dgtest::run_program("dg-prepare", "audio " + kSpeech + " -o " + (d / "f.npy").string());
  REQUIRE(r.exit_code == 0);
  r = dgtest::run_program("dg-sample", "--checkpoint " + text_ck + " --audio " + (d / "f.npy").string() +
                                           " --transcribe --word-vectors " + (d / "v.vec").string() + " --out " +
                                           (d / "c.bvh").string() + fast);
  CHECK(r.exit_code != 0);
  CHECK(r.output.find("needs the speech as a sound file") != std::string::npos);
  // Without word vectors the words could not be used: no automatic transcript, and --transcribe says why.
  r = dgtest::run_program("dg-sample", "--checkpoint " + text_ck + " --audio " + kSpeech + " --out " +
                                           (d / "e.bvh").string() + fast);
  CHECK(r.exit_code == 0);
  CHECK(!fs::exists(d / "e.words.tsv"));
  r = dgtest::run_program("dg-sample", "--checkpoint " + text_ck + " --audio " + kSpeech + " --transcribe --out " +
                                           (d / "g.bvh").string() + fast);
  CHECK(r.exit_code != 0);
  CHECK(r.output.find("give --word-vectors too") != std::string::npos);
}
