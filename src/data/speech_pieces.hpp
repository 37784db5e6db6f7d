// Splitting long speech into utterance-sized pieces at its pauses, so a recogniser decodes an
// hour of speech with bounded memory and latency (one piece at a time), and stretches without
// speech are never decoded at all.
//
// Silence is judged on 10 ms frame energies against a level taken from the file itself: a frame
// is quiet below max(noise floor + 10 dB, speech level − 30 dB, −70 dBFS), where the noise floor
// is the 10th and the speech level the 95th percentile of the frame energies. A pause is a run of
// quiet frames at least `min_pause_s` long; pieces are cut in pauses, and a pause-free stretch
// longer than `max_piece_s` is cut at its quietest 100 ms.
#pragma once
#include <cstdint>
#include <vector>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

struct SpeechPieceOptions {
  double max_piece_s = 20.0;  // no piece is longer (the decoder's utterance bound)
  double min_pause_s = 0.3;   // shorter quiet runs are gaps between words, not pauses
  double max_merge_gap_s = 1.0;  // pauses shorter than this join their neighbours into one piece (LM context)
  double padding_s = 0.2;     // quiet audio kept before and after the speech of a piece
  double min_speech_s = 0.1;  // a piece needs this much non-quiet audio, or it is dropped
};

struct SpeechPiece {
  int64_t begin = 0, end = 0;  // samples [begin, end) of the input
};

// The pieces of `samples` (mono, `rate` Hz) that hold speech, in order and disjoint. Silence,
// and input shorter than one 10 ms frame, gives none.
std::vector<SpeechPiece> split_at_pauses(const std::vector<float>& samples, int rate,
                                         const SpeechPieceOptions& options = {});

DG_NAMESPACE_END
