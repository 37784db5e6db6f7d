#include "data/skeleton.hpp"

#include <functional>
#include <unordered_set>

#include "tensor/error.hpp"
#include "tensor/h5.hpp"

DG_NAMESPACE_BEGIN

int Skeleton::index_of(const std::string& name) const {
  for (int j = 0; j < joints(); ++j)
    if (names[j] == name) return j;
  return -1;
}

int Skeleton::require(const std::string& name) const {
  const int j = index_of(name);
  DG_CHECK(j >= 0, "the skeleton has no joint named '", name, "'");
  return j;
}

void Skeleton::validate() const {
  const int n = joints();
  DG_CHECK(n > 0, "skeleton: no joints");
  DG_CHECK(parents.size() == names.size() && offsets.size() == names.size(), "skeleton: ", names.size(), " names, ",
           parents.size(), " parents and ", offsets.size(), " offsets");
  DG_CHECK(parents[0] == -1, "skeleton: joint 0 ('", names[0], "') must be the root");
  std::unordered_set<std::string> seen;
  for (int j = 0; j < n; ++j) {
    DG_CHECK(!names[j].empty(), "skeleton: joint ", j, " has no name");
    DG_CHECK(seen.insert(names[j]).second, "skeleton: the joint name '", names[j], "' appears twice");
    if (j > 0)
      DG_CHECK(parents[j] >= 0 && parents[j] < j, "skeleton: joint ", j, " ('", names[j], "') has parent ", parents[j],
               "; parents must precede their children and only joint 0 may be a root");
  }
  // Depth-first pre-order with children in index order must reproduce the index order.
  std::vector<std::vector<int>> children(n);
  for (int j = 1; j < n; ++j) children[parents[j]].push_back(j);
  int next = 0;
  std::function<void(int)> visit = [&](int j) {
    DG_CHECK(j == next, "skeleton: joint ", j, " ('", names[j], "') is not in depth-first order (expected joint ",
             next, " here)");
    ++next;
    for (int c : children[j]) visit(c);
  };
  visit(0);
}

Skeleton zeggs_skeleton(const std::vector<Vec3>& offsets) {
  Skeleton s;
  const char* names[] = {"Hips", "Spine", "Spine1", "Spine2", "Spine3", "Neck", "Neck1", "Head", "HeadEnd"};
  s.names.assign(std::begin(names), std::end(names));
  s.parents = {-1, 0, 1, 2, 3, 4, 5, 6, 7};
  // Each arm: shoulder, arm, forearm, hand, five fingers of four joints, then two end joints.
  for (const std::string side : {"Right", "Left"}) {
    const int shoulder = s.joints();
    s.names.push_back(side + "Shoulder"), s.parents.push_back(4);
    s.names.push_back(side + "Arm"), s.parents.push_back(shoulder);
    s.names.push_back(side + "ForeArm"), s.parents.push_back(shoulder + 1);
    s.names.push_back(side + "Hand"), s.parents.push_back(shoulder + 2);
    for (const char* finger : {"Thumb", "Index", "Middle", "Ring", "Pinky"})
      for (int k = 1; k <= 4; ++k) {
        s.parents.push_back(k == 1 ? shoulder + 3 : s.joints() - 1);
        s.names.push_back(side + "Hand" + finger + std::to_string(k));
      }
    s.names.push_back(side + "ForeArmEnd"), s.parents.push_back(shoulder + 3);
    s.names.push_back(side + "ArmEnd"), s.parents.push_back(shoulder + 2);
  }
  // Alike in shape to the arm loop, but other joints and parents: spelled out to read against the BVH.
  // Each leg: up-leg, leg, foot, toe, then the end joints of toe, leg and up-leg.
  for (const std::string side : {"Right", "Left"}) {
    const int up = s.joints();
    s.names.push_back(side + "UpLeg"), s.parents.push_back(0);
    s.names.push_back(side + "Leg"), s.parents.push_back(up);
    s.names.push_back(side + "Foot"), s.parents.push_back(up + 1);
    s.names.push_back(side + "ToeBase"), s.parents.push_back(up + 2);
    s.names.push_back(side + "ToeBaseEnd"), s.parents.push_back(up + 3);
    s.names.push_back(side + "LegEnd"), s.parents.push_back(up + 2);
    s.names.push_back(side + "UpLegEnd"), s.parents.push_back(up + 1);
  }
  if (offsets.empty()) {
    s.offsets.assign(s.names.size(), Vec3::Zero());
  } else {
    DG_CHECK(offsets.size() == s.names.size(), "zeggs_skeleton: ", offsets.size(), " offsets for ", s.names.size(),
             " joints");
    s.offsets = offsets;
  }
  return s;
}

void write_skeleton(H5File& file, const std::string& group, const Skeleton& s) {
  s.validate();
  std::vector<int64_t> parents(s.parents.begin(), s.parents.end());
  std::vector<double> offsets;  // (joints, 3)
  for (const Vec3& o : s.offsets) offsets.insert(offsets.end(), {o.x(), o.y(), o.z()});
  file.write_strings(group + "/names", s.names);
  file.write_i64(group + "/parents", parents, Shape({s.joints()}));
  file.write_f64(group + "/offsets", offsets, Shape({s.joints(), 3}));
}

Skeleton read_skeleton(const H5File& file, const std::string& group) {
  Skeleton s;
  s.names = file.read_strings(group + "/names");
  Shape shape;
  for (int64_t p : file.read_i64(group + "/parents")) s.parents.push_back(static_cast<int>(p));
  const std::vector<double> off = file.read_f64(group + "/offsets", &shape);
  DG_CHECK(shape.ndim() == 2 && shape[1] == 3 && shape[0] == static_cast<int64_t>(s.names.size()), file.filename(),
           ":", group, "/offsets: expected (", s.names.size(), ", 3)");
  for (size_t j = 0; j < s.names.size(); ++j) s.offsets.emplace_back(off[3 * j], off[3 * j + 1], off[3 * j + 2]);
  try {
    s.validate();
  } catch (const Error& e) {
    DG_FAIL(file.filename(), ":", group, ": ", e.what());
  }
  return s;
}

DG_NAMESPACE_END
