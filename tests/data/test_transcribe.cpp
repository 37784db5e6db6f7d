// Automatic transcripts with PocketSphinx (data/transcribe.hpp): accuracy and word timing on the
// speech fixture, and robustness to silence, tiny, clipped, resampled and stereo input. Skips
// when the fixture or Debian's pocketsphinx-en-us model is absent.
#include <catch2/catch.hpp>
#include <cmath>

#include "data/audio_io.hpp"
#include "data/transcribe.hpp"
#include "data/transcript_score.hpp"
#include "speech_test_util.hpp"
#include "tensor/error.hpp"

using namespace dg;

namespace {

bool model_missing() {
  if (pocketsphinx_model_available()) return false;
  WARN("PocketSphinx's US-English model (Debian's pocketsphinx-en-us) not found: skipping");
  return true;
}

// One model load for the whole file.
Transcriber& transcriber() {
  static Transcriber t;
  return t;
}

// tts.txt as it is spoken: "TTS" spelled out, "DiffuseStyleGesture+" and "2023" read aloud. The
// fixture's tts_words.tsv keeps the written forms (and ends before "video").
const char* kSpoken =
    "nice to meet you all this is a t t s synthesized audio for the diffuse style gesture plus entry to the genea "
    "challenge twenty twenty three demo video";
// The first 3.62 s of the fixture (up to the pause after "audio").
const char* kSpokenOpening = "nice to meet you all this is a t t s synthesized audio";

std::vector<TimedWord> untimed(const std::string& text) {
  std::vector<TimedWord> out;
  size_t pos = 0;
  while (pos < text.size()) {
    const size_t end = std::min(text.find(' ', pos), text.size());
    if (end > pos) out.push_back({0, 0, text.substr(pos, end - pos)});
    pos = end + 1;
  }
  return out;
}

double spoken_wer(const std::vector<TimedWord>& hyp, const char* reference) {
  return score_transcript(untimed(reference), hyp).word_error_rate();
}

std::string joined(const std::vector<TimedWord>& words) {
  std::string s;
  for (const TimedWord& w : words) s += (s.empty() ? "" : " ") + w.text;
  return s;
}

Audio opening_of_fixture() {
  Audio a = load_speech(dg_test::fixture("speech/tts.wav"), 16000);
  a.samples.resize(static_cast<size_t>(3.62 * 16000));
  return a;
}

}  // namespace

TEST_CASE("transcribe: the speech fixture against its word timings", "[asr]") {
  if (dg_test::fixtures_missing("speech/tts.wav") || model_missing()) return;
  const std::vector<TimedWord> hyp = transcribe_file(transcriber(), dg_test::fixture("speech/tts.wav"));
  INFO("transcript: " << joined(hyp));
  REQUIRE(!hyp.empty());
  for (size_t k = 0; k < hyp.size(); ++k) {
    CHECK(hyp[k].start < hyp[k].end);
    CHECK(hyp[k].end <= 9.27);
    if (k > 0) CHECK(hyp[k].start >= hyp[k - 1].end - 1e-9);
    CHECK(hyp[k].text.find_first_of("<[+(") == std::string::npos);  // no silence, filler or "(2)"
  }
  // Against tts_words.tsv as written: "TTS", "DiffuseStyleGesture", "GENEA" and "2023" cannot come
  // out of a recogniser spelled that way. Measured: WER 0.67 (16 hits, 5 subs, 9 insertions).
  const TranscriptScore s = score_transcript(read_word_timings(dg_test::fixture("speech/tts_words.tsv")), hyp);
  INFO("WER " << s.word_error_rate() << ", hits " << s.hits << ", start difference median "
              << s.start_difference_quantile(0.5) << " s, p90 " << s.start_difference_quantile(0.9) << " s");
  CHECK(s.word_error_rate() <= 0.8);
  CHECK(s.hits >= 14);
  // Word starts: measured median 0.07 s, p90 0.52 s. The tsv's own timings are off by a word
  // in places ("TTS" lasting 1.16 s, "audio" 0.14 s, "The" 1.29 s), which the 90th percentile sees.
  CHECK(s.start_difference_quantile(0.5) <= 0.12);
  CHECK(s.start_difference_quantile(0.9) <= 0.65);
  // Against the words as spoken: measured 0.14 (4 errors in 29: "emphasized", "that" for
  // "style", "jimmy a" for "genea").
  CHECK(spoken_wer(hyp, kSpoken) <= 0.25);
}

TEST_CASE("transcribe: silence, hiss and very short input give no words", "[asr]") {
  if (model_missing()) return;
  Audio a;
  a.rate = 16000;
  CHECK(transcriber().transcribe(a).empty());  // no samples
  a.samples.assign(3 * 16000, 0.0f);
  CHECK(transcriber().transcribe(a).empty());
  uint32_t state = 5;
  for (float& v : a.samples) {
    state = state * 1664525u + 1013904223u;
    v = float(4e-3 * (double(state >> 8) / double(1 << 24) - 0.5));
  }
  CHECK(transcriber().transcribe(a).empty());
  a.samples = dg_test::sine(200, 0.03, 16000, 0.5);  // 30 ms: shorter than any word
  CHECK(transcriber().transcribe(a).size() <= 1);
  // A 20 ms file through the whole speech path: a result, not a crash.
  const auto dir = dg_test::scratch_dir("transcribe_short");
  write_wav((dir / "short.wav").string(), dg_test::sine(300, 0.02, 44100, 0.3), 44100);
  CHECK(transcribe_file(transcriber(), (dir / "short.wav").string()).size() <= 1);
}

TEST_CASE("transcribe: clipped, 8 kHz, 44.1 kHz and stereo speech", "[asr]") {
  if (dg_test::fixtures_missing("speech/tts.wav") || model_missing()) return;
  const Audio base = opening_of_fixture();
  const std::vector<TimedWord> clean = transcriber().transcribe(base);
  INFO("clean: " << joined(clean));
  CHECK(spoken_wer(clean, kSpokenOpening) <= 0.25);

  // Clipping: 4x gain hard-limited to [-1, 1] clips 3.4% of the samples (measured: no word lost);
  // 20x (most of the speech clipped) leaves little to recognise but still gives words in range.
  for (float gain : {4.0f, 20.0f}) {
    Audio clipped = base;
    int64_t n_clipped = 0;
    for (float& v : clipped.samples) {
      n_clipped += std::fabs(gain * v) > 1.0f;
      v = std::clamp(gain * v, -1.0f, 1.0f);
    }
    const std::vector<TimedWord> c = transcriber().transcribe(clipped);
    INFO("gain " << gain << " (" << 100.0 * n_clipped / clipped.samples.size() << "% clipped): " << joined(c));
    if (gain == 4.0f) CHECK(spoken_wer(c, kSpokenOpening) <= 0.4);
    CHECK(!c.empty());
    for (const TimedWord& w : c) CHECK((w.start >= 0 && w.start < w.end && w.end <= 3.63));
  }

  // Files at other rates and with two channels go through prepare_speech (soxr to 16 kHz, mono).
  const auto dir = dg_test::scratch_dir("transcribe_rates");
  for (int rate : {8000, 44100}) {
    const std::string path = (dir / ("r" + std::to_string(rate) + ".wav")).string();
    write_wav(path, resample(base.samples, 16000, rate), rate);
    const std::vector<TimedWord> w = transcribe_file(transcriber(), path);
    INFO(rate << " Hz: " << joined(w));
    // 8 kHz loses everything above 4 kHz, where the wideband model looks for "s" and "t":
    // measured 0.54 ("nice to meet you all that but pete yet and effect audio").
    CHECK(spoken_wer(w, kSpokenOpening) <= (rate == 8000 ? 0.7 : 0.25));
  }
  const std::vector<float> at48 = resample(base.samples, 16000, 48000);
  std::vector<float> stereo(at48.size() * 2);  // (N, 2) interleaved: the right channel at half level
  for (size_t i = 0; i < at48.size(); ++i) stereo[2 * i] = at48[i], stereo[2 * i + 1] = 0.5f * at48[i];
  const std::string path = (dir / "stereo.wav").string();
  dg_test::write_sound(path, stereo, 2, 48000, SF_FORMAT_WAV | SF_FORMAT_PCM_16);
  const std::vector<TimedWord> st = transcribe_file(transcriber(), path);
  INFO("stereo 48 kHz: " << joined(st));
  CHECK(spoken_wer(st, kSpokenOpening) <= 0.25);
}

TEST_CASE("transcribe: wrong rates, bad model paths and bad settings are clear errors", "[asr]") {
  if (model_missing()) return;
  Audio a;
  a.rate = 8000;
  a.samples.assign(8000, 0.0f);
  CHECK_THROWS_WITH(transcriber().transcribe(a), Catch::Contains("16000 Hz") && Catch::Contains("8000 Hz"));
  a.rate = 16000;
  a.samples.assign(16000, 0.2f);
  for (size_t i = 0; i < a.samples.size(); ++i) a.samples[i] = float(0.3 * std::sin(0.1 * double(i)));
  a.samples[8000] = NAN;
  CHECK_THROWS_WITH(transcriber().transcribe(a), Catch::Contains("not a number"));

  TranscriberOptions o;
  o.model.dictionary = "/nonexistent/words.dict";
  CHECK_THROWS_WITH(Transcriber(o), Catch::Contains("/nonexistent/words.dict"));
  o = {};
  o.model.acoustic_model = "/tmp";
  CHECK_THROWS_WITH(Transcriber(o), Catch::Contains("acoustic model"));
  o = {};
  o.decoder_args = {{"-no_such_setting", "1"}};
  CHECK_THROWS_WITH(Transcriber(o), Catch::Contains("decoder settings"));
  o.decoder_args = {{"beam", "1e-40"}};
  CHECK_THROWS_WITH(Transcriber(o), Catch::Contains("'beam'"));
  CHECK_THROWS_WITH(transcribe_file(transcriber(), "/nonexistent/speech.wav"), Catch::Contains("/nonexistent/speech.wav"));
}
