// The skeleton a motion is defined on: joint names, parents and rest offsets. Datasets and
// checkpoints store it so that features can be turned back into BVH files on the skeleton the
// data was built from (SPEC §6).
#pragma once
#include <string>
#include <vector>

#include "data/rotation.hpp"

DG_NAMESPACE_BEGIN

class H5File;

struct Skeleton {
  std::vector<std::string> names;
  std::vector<int> parents;  // -1 for the root; parents[j] < j
  std::vector<Vec3> offsets;  // (joints) rest translation from the parent, cm

  int joints() const { return static_cast<int>(names.size()); }
  int index_of(const std::string& name) const;  // -1 when absent
  int require(const std::string& name) const;   // dg::Error naming the joint when absent
  // A dg::Error unless there is exactly one root (joint 0), sizes agree, names are unique and
  // the joints are in depth-first pre-order (the order a BVH file lists them in).
  void validate() const;
  bool operator==(const Skeleton&) const = default;
};

// The 75-joint ZeroEGGS hierarchy (names and parents as in ZeroEGGS' data definition) with the
// given offsets; with no offsets, all zero (for writing features whose frame 0 supplies them).
Skeleton zeggs_skeleton(const std::vector<Vec3>& offsets = {});

// HDF5: <group>/names (strings), <group>/parents (int64), <group>/offsets (float64, joints×3).
void write_skeleton(H5File& file, const std::string& group, const Skeleton& skeleton);
Skeleton read_skeleton(const H5File& file, const std::string& group);

DG_NAMESPACE_END
