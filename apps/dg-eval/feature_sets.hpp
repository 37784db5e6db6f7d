// Reading dg-eval's inputs: an (n, d) feature set from .npy, and folders of motion files
// matched by name.
#pragma once
#include <string>
#include <vector>

#include "data/feature_matrix.hpp"

namespace dg {

// An (n, d) float32/float64 .npy as a matrix; another rank, no rows or non-finite values are
// dg::Errors naming the file.
FeatureMatrix read_feature_set(const std::string& path);

// The .bvh and .npy files of a folder, sorted by name; a missing folder or one without such
// files is a dg::Error naming it.
std::vector<std::string> motion_files(const std::string& dir);

// The real name a generated file's stem belongs to: the stem itself, or the longest real name
// followed by "." (so "clip.seed2" is another sample of "clip"); "" when none.
std::string match_real_name(const std::string& stem, const std::vector<std::string>& real_names);

}  // namespace dg
