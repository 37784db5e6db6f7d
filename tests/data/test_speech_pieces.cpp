// Splitting speech at its pauses (data/speech_pieces.hpp) and scoring transcripts
// (data/transcript_score.hpp): the two pieces of automatic transcription that need no model.
#include <catch2/catch.hpp>
#include <cmath>

#include "data/speech_pieces.hpp"
#include "data/transcript_score.hpp"
#include "tensor/error.hpp"

using namespace dg;

namespace {

// Noise bursts of `burst_s` at amplitude 0.3 separated by `gap_s` of faint noise (-80 dB).
std::vector<float> bursts(int count, double burst_s, double gap_s, int rate) {
  std::vector<float> x;
  uint32_t state = 7;
  auto noise = [&] {
    state = state * 1664525u + 1013904223u;
    return float(double(state >> 8) / double(1 << 24) - 0.5);
  };
  for (int b = 0; b < count; ++b) {
    for (int i = 0; i < int(gap_s * rate); ++i) x.push_back(2e-4f * noise());
    for (int i = 0; i < int(burst_s * rate); ++i) x.push_back(0.6f * noise());
  }
  for (int i = 0; i < int(gap_s * rate); ++i) x.push_back(2e-4f * noise());
  return x;
}

std::vector<TimedWord> words(const std::string& text, double step = 0.5) {
  std::vector<TimedWord> out;
  size_t pos = 0;
  while (pos < text.size()) {
    const size_t end = std::min(text.find(' ', pos), text.size());
    if (end > pos) out.push_back({step * out.size(), step * out.size() + step * 0.8, text.substr(pos, end - pos)});
    pos = end + 1;
  }
  return out;
}

}  // namespace

TEST_CASE("speech pieces: one piece per burst, padded into the pauses", "[asr]") {
  const int rate = 16000;
  const std::vector<float> x = bursts(4, 0.5, 0.6, rate);  // bursts start at 0.6, 1.7, 2.8, 3.9 s
  SpeechPieceOptions o;
  o.max_merge_gap_s = 0;  // keep every pause
  const std::vector<SpeechPiece> p = split_at_pauses(x, rate, o);
  REQUIRE(p.size() == 4);
  for (int k = 0; k < 4; ++k) {
    const double burst_begin = 0.6 + 1.1 * k, burst_end = burst_begin + 0.5;
    INFO("piece " << k << ": " << p[k].begin / double(rate) << " .. " << p[k].end / double(rate));
    CHECK(p[k].begin / double(rate) == Approx(burst_begin - o.padding_s).margin(0.011));
    CHECK(p[k].end / double(rate) == Approx(burst_end + o.padding_s).margin(0.011));
    if (k > 0) CHECK(p[k].begin >= p[k - 1].end);
  }
  // Pauses shorter than the merge gap join the bursts into one piece.
  const std::vector<SpeechPiece> merged = split_at_pauses(x, rate);
  REQUIRE(merged.size() == 1);
  CHECK(merged[0].begin / double(rate) == Approx(0.4).margin(0.011));
  CHECK(merged[0].end / double(rate) == Approx(4.6).margin(0.011));
}

TEST_CASE("speech pieces: pause-free speech is cut into pieces within the bound", "[asr]") {
  const int rate = 16000;
  // 50 s of syllable-rate modulated noise that never falls quiet for a pause.
  std::vector<float> x(50 * rate);
  uint32_t state = 3;
  for (size_t i = 0; i < x.size(); ++i) {
    state = state * 1664525u + 1013904223u;
    const double env = 0.55 + 0.45 * std::sin(2 * M_PI * 3.3 * double(i) / rate);
    x[i] = float(0.3 * env * (double(state >> 8) / double(1 << 24) - 0.5));
  }
  SpeechPieceOptions o;
  o.max_piece_s = 12;
  const std::vector<SpeechPiece> p = split_at_pauses(x, rate, o);
  REQUIRE(p.size() >= 5);
  CHECK(p.front().begin == 0);
  CHECK(p.back().end == static_cast<int64_t>(x.size()));
  for (size_t k = 0; k < p.size(); ++k) {
    CHECK(p[k].end - p[k].begin <= 12 * rate);
    if (k + 1 < p.size()) CHECK(p[k].end - p[k].begin >= 6 * rate - rate / 10);  // cuts in the bound's second half
    if (k > 0) CHECK(p[k].begin == p[k - 1].end);          // forced cuts leave no gap
  }
}

TEST_CASE("speech pieces: silence, near-silence and tiny input give no pieces", "[asr]") {
  CHECK(split_at_pauses(std::vector<float>(3 * 16000, 0.0f), 16000).empty());
  // Steady hiss at about -55 dBFS: no frame stands out from the noise floor.
  std::vector<float> hiss(3 * 16000);
  uint32_t state = 11;
  for (float& v : hiss) {
    state = state * 1664525u + 1013904223u;
    v = float(6e-3 * (double(state >> 8) / double(1 << 24) - 0.5));
  }
  CHECK(split_at_pauses(hiss, 16000).empty());
  CHECK(split_at_pauses(std::vector<float>(100, 0.5f), 16000).empty());  // shorter than a frame
  CHECK(split_at_pauses({}, 16000).empty());
  SpeechPieceOptions bad;
  bad.max_piece_s = 0.5;
  CHECK_THROWS_AS(split_at_pauses(hiss, 16000, bad), Error);
}

TEST_CASE("transcript score: word error rate and start differences of the hits", "[asr]") {
  const std::vector<TimedWord> ref = words("the quick brown fox jumps");
  std::vector<TimedWord> hyp = words("the quick crown fox jumps high");
  for (TimedWord& w : hyp) w.start += 0.1;
  const TranscriptScore s = score_transcript(ref, hyp);
  CHECK(s.reference_words == 5);
  CHECK(s.hits == 4);
  CHECK(s.substitutions == 1);
  CHECK(s.insertions == 1);
  CHECK(s.deletions == 0);
  CHECK(s.word_error_rate() == Approx(2.0 / 5));
  REQUIRE(s.start_differences.size() == 4);
  CHECK(s.start_difference_quantile(0.5) == Approx(0.1));
  // Normalisation first: case, punctuation and contractions do not count as errors.
  const TranscriptScore n = score_transcript(words("Don't stop, it's fine."), words("do not stop it is fine"));
  CHECK(n.word_error_rate() == 0);
  CHECK(score_transcript(words("a b c"), {}).deletions == 3);
  CHECK(score_transcript({}, {}).word_error_rate() == 0);
  CHECK(std::isnan(score_transcript({}, {}).start_difference_quantile(0.5)));
}
