// A synthetic ZeroEGGS-like dataset with a known, learnable structure, for the quick start and
// for tests that check whether a trained model learned its conditioning:
//  - speech: voiced bursts (harmonics under a syllable-rate envelope) forming words and phrases,
//    separated by pauses; each word is written with its exact timing;
//  - motion (60 fps, the 75-joint ZeroEGGS skeleton, arms hanging at rest) made the way
//    speakers gesture: the hands rise into the gesture space just before each phrase and sink
//    back after it; beat strokes (a dip of the hands, a nod) fall on word onsets, louder words
//    giving larger strokes; fingers open while gesturing; the body drifts slowly all the time;
//  - each of the six emotions sets a distinct posture (spine, head and arm angles), gesture
//    amplitude (stroke size, how high the hands go) and tempo (beats per second at most, and
//    stroke length 1/tempo), and shifts the speaking rate and pitch a little: one voice in
//    every style, varied per take, so that the speech alone does not name the emotion.
//  The motion is thus a local function of the speech (its phrases and word onsets) up to the
//  random choice of which hand strokes, the sideways part of each stroke and the idle drift.
// Everything is a function of (seed, style, take), so the same seed gives identical files.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "data/motion.hpp"

DG_NAMESPACE_BEGIN

struct SyntheticOptions {
  uint64_t seed = 1;
  int train_takes_per_style = 10;
  int valid_takes_per_style = 1;
  double seconds = 16.0;      // per take
  int audio_rate = 16000;
  std::string skeleton_bvh;   // rest offsets from this BVH (e.g. Geno_stance.bvh); "" = built-in
};

// The per-style parameters (exposed so tests can check what a model should have learned).
struct SyntheticStyle {
  std::string name;
  double spine_bend, head_pitch, arm_raise, arm_spread;  // posture, radians
  double amplitude;                                      // stroke size, radians
  double tempo;                                          // beats per second at most, Hz
  double speech_rate;                                    // words per second
  double pitch;                                          // f0, Hz
};
const std::vector<SyntheticStyle>& synthetic_styles();  // the six emotions, in one-hot order

struct SyntheticTake {
  std::string name;  // "<NNN>_<Style>_<k>"
  Motion motion;     // 60 fps
  std::vector<float> audio;  // mono at options.audio_rate
  std::vector<double> loudness;  // (motion frames) the speech envelope, smoothed, [0, 1]
  struct Word {
    double start, end;
    std::string text;
  };
  std::vector<Word> words;
  double pitch = 0, speech_rate = 0;  // this take's voice: the style's, varied per take
};

// Offsets of a plausible 75-joint ZeroEGGS body in cm (Y up, facing +Z), for when no rest-pose
// BVH is available.
std::vector<Vec3> builtin_zeggs_offsets();

// The pose gestures are added to: frame 0 of options.skeleton_bvh (e.g. Geno's stance) or the
// built-in offsets, both T-poses, with the arms lowered to hang. One frame.
Motion synthetic_rest_pose(const SyntheticOptions& options);

// Gestures are rotations about world axes of the rest pose, so they mean the same on any rig.
SyntheticTake make_synthetic_take(const SyntheticOptions& options, int style_index, int take, const Motion& rest);

// Writes DIR/train/<name>.{bvh,wav,words.tsv} and DIR/valid/... for every style and take.
// Returns the number of takes written.
int write_synthetic_dataset(const std::string& dir, const SyntheticOptions& options);

DG_NAMESPACE_END
