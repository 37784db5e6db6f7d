// The ZeroEGGS release (`original/` + info.csv + per-take speaker CSVs) turned into trimmed,
// silenced, time-stretched takes, as ZeroEGGS' data pipeline does it (SPEC §9):
//  1. timecodes HH:MM:SS:FF → 1/60 s units (FF counts 1/30 s for audio_start_time, 1/60 s for
//     the others); audio samples [round((s − a0)·16000/60), round((e − a0)·16000/60)),
//     animation frames [s − n0, e − n0);
//  2. silence everything outside the speaker's regions (rows of <wav stem>.csv whose "#" holds
//     "R"; Start/End as M:SS.mmm);
//  3. stretches by 0.9/1.0/1.1: ⌊r·n⌋ samples of the not-a-knot cubic spline through the
//     original samples at linspace(0, n − 1, ⌊r·n⌋); quaternions are unrolled first and
//     renormalised after.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "data/feature_matrix.hpp"
#include "data/motion.hpp"

DG_NAMESPACE_BEGIN

struct ZeggsTake {
  std::string audio_filename, anim_bvh, style;
  bool validation = false;
  int64_t audio_start_sample = 0, audio_end_sample = 0;  // [start, end) at 16 kHz
  int64_t anim_start_frame = 0, anim_end_frame = 0;      // [start, end) at 60 fps
  int line = 0;                                          // in info.csv
};

// "HH:MM:SS:FF" → units of 1/60 s; FF is multiplied by frame_units (2 for a 30 fps timecode).
int64_t timecode_to_sixtieths(const std::string& timecode, int frame_units, const std::string& where);

// Every row of info.csv with its trim indices; negative indices are an error naming the row.
std::vector<ZeggsTake> read_zeggs_info(const std::string& info_csv, int audio_rate = 16000);

// Speaker regions from a speaker-timing CSV as a 0/1 mask of n_samples.
std::vector<uint8_t> speaker_mask(const std::string& csv_path, int64_t n_samples, int rate = 16000);

// ⌊ratio·n⌋ as ZeroEGGS computes it (int(ratio * n) in float64).
int64_t stretched_length(int64_t n, double ratio);

// numpy.linspace(0, n − 1, m): the positions the stretched samples are taken at.
std::vector<double> stretch_positions(int64_t n, int64_t m);

// Per column, the not-a-knot cubic spline through rows 0…n−1 (at x = 0…n−1), sampled at
// stretch_positions(n, m). n = 2 is linear, n = 3 the parabola. (m, cols)
FeatureMatrix cubic_resample_not_a_knot(const FeatureMatrix& rows, int64_t m);
std::vector<float> cubic_resample_not_a_knot(const std::vector<float>& samples, int64_t m);

// Quaternion tracks (frames, joints·4, w x y z per joint): unrolled so consecutive quaternions
// of a joint have a non-negative dot product, resampled like the positions, renormalised.
FeatureMatrix stretch_quaternions(const FeatureMatrix& quats, int64_t m);

// ---- the same steps on whole motions -------------------------------------------------------

// Frames [begin, end) of a motion; out-of-range bounds are a dg::Error naming `what`.
Motion trim_motion(const Motion& motion, int64_t begin, int64_t end, const std::string& what);

// m frames by the not-a-knot cubic through every joint's local positions and (unrolled,
// renormalised) rotations at stretch_positions(frames, m). The frame time is unchanged: the
// motion plays r times longer at the same rate, like the stretched audio at 16 kHz.
Motion stretch_motion(const Motion& motion, int64_t m);

// Puts frame 0's root on the origin facing +Z (SPEC §9 step 4): subtracts frame 0's root XZ
// from every root position and removes frame 0's root yaw, taken as the (w, 0, y, 0) part of
// its rotation — normalised [ours; the reference leaves it unnormalised].
void centre_motion(Motion& motion);

DG_NAMESPACE_END
