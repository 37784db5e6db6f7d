// Scoring a set of generated motions against recorded ones (the `dg-eval --real/--generated`
// and `sample-and-score` table): FGD in several feature spaces, MSE per emotion, motion
// statistics per joint group, beat consistency and diversity.
//
// Feature spaces (the paper's Table 3 and ours):
//   features   the 1141-d motion features per 20 fps frame (normalised with the given
//              statistics, else raw)
//   rotations  the 225-d local joint rotations (75 joints × 3 ZYX Euler angles, radians) per
//              20 fps frame, as a BVH stores them
//   encoder    the embedding of a gesture autoencoder (`dg-eval train-encoder`), per window
#pragma once
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "data/bvh.hpp"
#include "data/feature_matrix.hpp"
#include "data/norm_stats.hpp"
#include "eval/motion_stats.hpp"

DG_NAMESPACE_BEGIN

// One motion file reduced to what the score needs.
struct ScoredMotion {
  std::string name;      // the match key (generated files match the real file of this name)
  std::string emotion;   // "" = unknown (no per-emotion MSE)
  FeatureMatrix features;   // (frames at 20 fps, D) normalised when stats were given, else raw
  FeatureMatrix rotations;  // (frames at 20 fps, 3·joints) radians; empty for feature files
  bool has_positions = false;
  GroupStats groups;             // BVH files only
  JointPositions positions_20;   // world positions at 20 fps (diversity), BVH files only
  double beat_consistency = std::numeric_limits<double>::quiet_NaN();  // with speech onsets
};

struct ScoreOptions {
  double fps = 20;
  const NormStats* stats = nullptr;  // normalise the 1141-d features (MSE, FGD) when set
};

// From a BVH: every field; `onsets` (seconds) give beat consistency when non-empty.
ScoredMotion score_bvh(const Bvh& bvh, const std::string& name, const std::vector<double>& onsets,
                       const ScoreOptions& options);
// From (frames, D) raw 1141-d features at options.fps: features only.
ScoredMotion score_features(const FeatureMatrix& raw, const std::string& name, const ScoreOptions& options);

struct ScoreReport {
  std::vector<std::pair<std::string, double>> figures;  // ordered key=value
  std::vector<std::pair<std::string, std::string>> notes;  // e.g. features_space=normalised
  double get(const std::string& key) const;
};

// `real` and `generated` are matched by name; several generated motions may share a name (the
// same speech with different seeds: diversity). `encoder_real/generated` are optional embedding
// sets (rows = windows). Empty sets and generated names without a real one are dg::Errors.
ScoreReport score_sets(const std::vector<ScoredMotion>& real, const std::vector<ScoredMotion>& generated,
                       const ScoreOptions& options, const FeatureMatrix* encoder_real = nullptr,
                       const FeatureMatrix* encoder_generated = nullptr);

DG_NAMESPACE_END
