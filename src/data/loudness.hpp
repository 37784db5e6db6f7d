// Loudness (ITU-R BS.1770 integrated loudness, LUFS) and static gain normalisation.
//
// Two measurements, because the project needs two different things:
//  - ebur128_integrated_loudness: libebur128 (EBU R128, the standard's K-weighting obtained from
//    the analog prototype at any rate). Used for our own static −23 LUFS gain (SPEC §7 [ours]).
//  - bs1770_loudness_pyloudnorm: the measurement ZeroEGGS applies before its log-mel feature
//    (pyloudnorm's Meter): RBJ biquads *designed at the signal's rate* (high shelf +4 dB at
//    1500 Hz, Q 1/√2; high pass 38 Hz, Q 0.5), 400 ms blocks with 75 % overlap, −70 LUFS
//    absolute and −10 LU relative gates. The biquads differ from libebur128's at 16 kHz, so the
//    two disagree by a few hundredths of a LU (see tests/data/test_speech_audio.cpp); the reference
//    rounds each filter stage to float32, which is reproduced here.
#pragma once
#include <vector>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

// -inf for silence (every block below the absolute gate). Requires at least 400 ms of audio.
double ebur128_integrated_loudness(const std::vector<float>& samples, int rate);
double bs1770_loudness_pyloudnorm(const std::vector<float>& samples, int rate);

// The gain factor that moves `measured_lufs` to `target_lufs`; 1 when the measurement is not
// finite (silence gets no gain instead of an infinite one).
double loudness_gain(double measured_lufs, double target_lufs);

// One static gain to target_lufs with libebur128 (our training and inference normalisation).
// Returns the gain applied.
double normalize_loudness_ebur128(std::vector<float>& samples, int rate, double target_lufs = -23.0);

DG_NAMESPACE_END
