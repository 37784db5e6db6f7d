#include "data/speech_pieces.hpp"

#include <algorithm>
#include <cmath>

#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

namespace {

struct FrameRange {
  int64_t begin = 0, end = 0;          // frames [begin, end)
  bool cut_before = false, cut_after = false;  // forced cuts inside speech: no padding there
};

// (n,) energy in dB of each 10 ms frame.
std::vector<double> frame_energy_db(const std::vector<float>& x, int64_t hop) {
  const int64_t n = static_cast<int64_t>(x.size()) / hop;
  std::vector<double> e(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) {
    double sum = 0;
    for (int64_t k = i * hop; k < (i + 1) * hop; ++k) sum += double(x[k]) * x[k];
    e[i] = 10.0 * std::log10(sum / hop + 1e-12);
  }
  return e;
}

double percentile(std::vector<double> v, double q) {
  const size_t k = static_cast<size_t>(q * (v.size() - 1));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

// The quietest `width`-frame window starting in [lo, hi): where a pause-free stretch is cut.
int64_t quietest_cut(const std::vector<double>& e, int64_t lo, int64_t hi, int64_t width) {
  int64_t best = lo;
  double best_sum = INFINITY;
  for (int64_t s = lo; s < hi; ++s) {
    double sum = 0;
    for (int64_t k = s; k < std::min<int64_t>(s + width, e.size()); ++k) sum += e[k];
    if (sum < best_sum) best_sum = sum, best = s;
  }
  return best + width / 2;
}

}  // namespace

std::vector<SpeechPiece> split_at_pauses(const std::vector<float>& samples, int rate, const SpeechPieceOptions& o) {
  DG_CHECK(rate >= 100, "split_at_pauses: bad sample rate ", rate);
  DG_CHECK(o.max_piece_s >= 1.0 && o.min_pause_s > 0 && o.padding_s >= 0 && o.max_merge_gap_s >= 0,
           "split_at_pauses: bad options (max_piece_s >= 1, min_pause_s > 0, padding and merge gap >= 0)");
  const int64_t hop = rate / 100;  // 10 ms
  const std::vector<double> e = frame_energy_db(samples, hop);  // (n,)
  const int64_t n = static_cast<int64_t>(e.size());
  if (n == 0) return {};
  auto frames = [](double seconds) { return static_cast<int64_t>(std::lround(seconds * 100.0)); };
  const int64_t min_pause = std::max<int64_t>(1, frames(o.min_pause_s)), max_piece = frames(o.max_piece_s);
  const int64_t merge_gap = frames(o.max_merge_gap_s), pad = frames(o.padding_s);
  const int64_t min_speech = std::max<int64_t>(1, frames(o.min_speech_s));

  const double floor_db = percentile(e, 0.10), speech_db = percentile(e, 0.95);
  const double quiet_db = std::max({floor_db + 10.0, speech_db - 30.0, -70.0});
  std::vector<char> loud(static_cast<size_t>(n));  // (n,)
  for (int64_t i = 0; i < n; ++i) loud[i] = e[i] >= quiet_db;

  // Speech regions: runs of loud frames, bridging quiet runs shorter than a pause.
  std::vector<FrameRange> regions;
  for (int64_t i = 0; i < n; ++i) {
    if (!loud[i]) continue;
    if (!regions.empty() && i - regions.back().end < min_pause) regions.back().end = i + 1;
    else regions.push_back({i, i + 1});
  }
  // Neighbouring regions join while the gap is short and the piece stays within bounds.
  std::vector<FrameRange> merged;
  for (const FrameRange& r : regions) {
    if (!merged.empty() && r.begin - merged.back().end < merge_gap && r.end - merged.back().begin <= max_piece)
      merged.back().end = r.end;
    else merged.push_back(r);
  }
  // Pause-free stretches longer than the bound are cut at their quietest 100 ms.
  std::vector<FrameRange> pieces;
  for (FrameRange r : merged) {
    while (r.end - r.begin > max_piece) {
      const int64_t cut = quietest_cut(e, r.begin + max_piece / 2, r.begin + max_piece - 5, 10);
      pieces.push_back({r.begin, cut, r.cut_before, true});
      r.begin = cut, r.cut_before = true;
    }
    pieces.push_back(r);
  }

  std::vector<SpeechPiece> out;
  for (size_t k = 0; k < pieces.size(); ++k) {
    const FrameRange& p = pieces[k];
    int64_t speech = 0;
    for (int64_t i = p.begin; i < p.end; ++i) speech += loud[i];
    if (speech < min_speech) continue;
    // Padding reaches at most halfway to the neighbouring piece.
    const int64_t prev_end = k > 0 ? pieces[k - 1].end : -2 * pad;
    const int64_t next_begin = k + 1 < pieces.size() ? pieces[k + 1].begin : n + 2 * pad;
    const int64_t b = p.cut_before ? p.begin : std::max<int64_t>({0, p.begin - pad, (prev_end + p.begin + 1) / 2});
    const int64_t f = p.cut_after ? p.end : std::min<int64_t>({n, p.end + pad, (p.end + next_begin) / 2});
    SpeechPiece s;
    s.begin = b * hop;
    s.end = f == n ? static_cast<int64_t>(samples.size()) : f * hop;
    out.push_back(s);
  }
  return out;
}

DG_NAMESPACE_END
