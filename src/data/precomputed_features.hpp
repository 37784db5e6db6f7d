// Speech features computed elsewhere (e.g. WavLM-Large's last layer, 1024-d at 50 fps), read
// from .npy or HDF5 and brought to the motion frame rate.
//
// DSG interpolates WavLM's 219 frames of a 4.4 s window linearly with align_corners=True to the
// window's 88 motion frames. For a whole file we apply the same rule to the whole file: its S
// source frames map onto its n motion frames with frame 0 → 0 and frame S−1 → n−1.
#pragma once
#include <cstdint>
#include <string>

#include "data/feature_matrix.hpp"

DG_NAMESPACE_BEGIN

// A (frames, A) matrix from `path`: .npy (float32/float64, 2-D) or .h5/.hdf5 (the dataset named
// `h5_dataset`, default "/features", any float type). Other shapes are a dg::Error naming the file.
FeatureMatrix read_precomputed_features(const std::string& path, const std::string& h5_dataset = "/features");

// torch.nn.functional.interpolate(mode='linear', align_corners=True) along the rows:
// out[i] = src at position i·(S−1)/(n−1). (n, A)
FeatureMatrix interpolate_align_corners(const FeatureMatrix& src, int64_t n_out);

// Whole-file conversion from src_fps to fps for n_out motion frames (see above). The durations
// must agree within `tolerance_s` seconds, otherwise the features belong to another recording.
FeatureMatrix precomputed_to_motion_rate(const FeatureMatrix& src, double src_fps, double fps, int64_t n_out,
                                         const std::string& what, double tolerance_s = 1.0);

DG_NAMESPACE_END
