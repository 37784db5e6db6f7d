// Whether a model learned its conditioning, measured from motion alone (the `dg-eval learning`
// figures): does the generated motion follow the speech, show the emotion it was asked for,
// match the distribution of the recorded motion, and stay as smooth as the recordings?
//
//   speech     Pearson r between the wrist speed (relative to the hips, 20 fps) and the speech
//              loudness envelope, both smoothed by a centred 0.5 s moving average (11 frames),
//              per motion; the mean over samples. Control: each sample against another held-out
//              clip's envelope (truncated to the shorter). Truth: the recordings themselves.
//              The same with the wrist height above the hips in place of the speed
//              (speech_r_height*): speed follows the beats, height how far the hands are raised
//              while speaking, the slower part of gesture (its sign is the data's: compare with
//              the truth's).
//   emotion    a nearest-centroid classifier (emotion_classifier.hpp) fitted on the training
//              clips' segments; each sample is classified by its mean segment features, with
//              all groups and with each group alone. Chance = 1 / number of emotions.
//   distribution  Fréchet distance (frechet.hpp) between PCA projections (k = 16, fitted on the
//              training frames) of the 1141-d pose features normalised with the model's
//              statistics: samples vs held-out truth, and the baselines train truth vs held-out
//              truth, every held-out frame replaced by its emotion's training mean pose, and by
//              the overall training mean pose.
//   jerk       mean per-frame acceleration |p[t+1] − 2p[t] + p[t−1]|·fps² (cm/s²) at 60 fps of
//              the hips and of the wrists (world positions), samples vs truth.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "data/bvh.hpp"
#include "data/feature_matrix.hpp"
#include "data/norm_stats.hpp"
#include "eval/body_track.hpp"
#include "eval/emotion_classifier.hpp"

DG_NAMESPACE_BEGIN

struct LearningOptions {
  double fps = 20;             // the rate speech following and emotion are measured at
  double jerk_fps = 60;        // the rate acceleration is measured at
  double smooth_seconds = 0.5; // the centred moving average applied to speed and envelope
  int pca_components = 16;
  int64_t max_pca_frames = 20000;  // training frames kept for the PCA (evenly strided beyond)
  SegmentOptions segments;
};

// One motion, reduced to what the figures need (so that long datasets need not be held as BVHs).
struct MeasuredMotion {
  std::string name;
  int emotion = -1;              // index into LearningData::emotions; -1 = none of them
  int clip = -1;                 // samples: the held-out clip whose speech was used
  BodyTrack track;               // at options.fps
  FeatureMatrix pose;            // (frames / pose_stride, motion_dim) normalised pose features
  double root_acceleration = 0;  // cm/s² at options.jerk_fps
  double wrist_acceleration = 0;
};

// Measures one BVH. `pose_stride` keeps every n-th frame of the pose features (for training
// sets larger than max_pca_frames). Mismatched skeletons or statistics are dg::Errors naming
// the BVH.
MeasuredMotion measure_motion(const Bvh& bvh, const NormStats& stats, const LearningOptions& options,
                              int pose_stride = 1);

struct LearningData {
  std::vector<std::string> emotions;          // the model's one-hot order
  std::vector<MeasuredMotion> train, valid;   // recorded motion
  std::vector<std::vector<double>> envelopes; // (valid clips)(frames at options.fps) speech loudness
  std::vector<MeasuredMotion> samples;        // generated: clip = index into valid
  std::string envelope_source;                // how the envelopes were obtained (for the report)
};

struct LearningReport {
  // Ordered (key, value) figures, as printed and written to JSON.
  std::vector<std::pair<std::string, double>> figures;
  std::vector<std::string> emotions;
  std::vector<std::vector<int>> confusion;  // (asked emotion, predicted emotion) sample counts
  std::string envelope_source;
  double get(const std::string& key) const;  // a dg::Error for an unknown key
};

LearningReport evaluate_learning(const LearningData& data, const LearningOptions& options = {});

DG_NAMESPACE_END
