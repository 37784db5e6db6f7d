// A nearest-centroid emotion classifier on motion alone, to tell whether generated motion shows
// the emotion it was asked for. Per segment of motion (4 s by default) three groups of features:
//   posture    the mean local 6-D rotation of each posture joint (body_track.hpp): 78 values
//   amplitude  per hand, the spread of the wrist around its mean position relative to the hips
//              (√ of the summed per-axis variances, cm) and the mean wrist speed (cm/s): 4 values
//   tempo      the dominant frequency of the wrist position relative to the hips (the peak of
//              its power spectrum over 0.25–8 Hz, both hands and all axes summed), and the rate
//              of sign changes of the wrist velocity (per second, after a 3-frame average
//              against jitter), averaged over hands and axes: 2 values
// Each value is z-scored on the training segments, and each group is weighted by 1/√(its size)
// so that the three groups weigh the same in the distance whatever their sizes.
#pragma once
#include <string>
#include <vector>

#include "eval/body_track.hpp"

DG_NAMESPACE_BEGIN

enum class FeatureGroup { All, Posture, Amplitude, Tempo };
const char* feature_group_name(FeatureGroup g);  // "all" | "posture" | "amplitude" | "tempo"

struct SegmentOptions {
  double seconds = 4.0;      // segment length
  double min_seconds = 1.0;  // a shorter motion (or final remainder) gives no segment
};

// The feature vector of frames [begin, end) of a track (posture | amplitude | tempo).
std::vector<double> segment_features(const BodyTrack& track, int64_t begin, int64_t end);
// One vector per whole segment; a remainder of at least min_seconds forms a last, shorter one;
// a motion shorter than min_seconds gives one segment of the whole motion.
std::vector<std::vector<double>> track_segments(const BodyTrack& track, const SegmentOptions& options = {});
// The mean of a motion's segment vectors: what a whole motion is classified by.
std::vector<double> mean_features(const std::vector<std::vector<double>>& segments);

class NearestCentroid {
 public:
  // features[i] of class labels[i] in [0, classes); a class without samples never wins.
  void fit(const std::vector<std::vector<double>>& features, const std::vector<int>& labels, int classes);
  // The nearest class using one group or all; -1 if no class has samples.
  int predict(const std::vector<double>& features, FeatureGroup group = FeatureGroup::All) const;
  int classes() const { return static_cast<int>(centroids_.size()); }

 private:
  std::vector<double> scaled(const std::vector<double>& x) const;  // z-scored and group-weighted
  std::vector<double> mean_, scale_;                               // (dims)
  std::vector<std::vector<double>> centroids_;                     // (classes, dims), scaled
  std::vector<bool> present_;
};

// The dimensions [begin, end) of a group in the feature vector.
struct GroupRange {
  int begin, end;
};
GroupRange feature_group_range(FeatureGroup g);

DG_NAMESPACE_END
