// A motion as something to draw: the world position of every joint and End Site in every frame
// (by the data layer's forward kinematics), which body side each point is on, where the head is,
// and the figure's own axes (up, left, forward) that the cameras are placed by.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "data/bvh.hpp"
#include "data/rotation.hpp"

DG_NAMESPACE_BEGIN

enum class BodySide : uint8_t { Centre, Left, Right };

// Which side a joint name says it is on: "Left…"/"Right…", "…_L"/"…_R", ".l"/".r", "L_…"/"R_…",
// or CMU-style "lShldr"/"rThigh". Centre when the name says nothing.
BodySide side_from_name(const std::string& name);

struct Figure {
  std::string label;  // shown above the figure (the file name unless --labels says otherwise)
  std::vector<std::string> names;  // (points) the BVH joints in file order, then one "<joint>/end" per End Site
  std::vector<int> parents;        // (points) -1 for the root; parents[i] < i
  std::vector<BodySide> sides;     // (points) from the name, else inherited from the parent
  int head = -1;                   // the point whose joint name is "Head" (or contains "head"), -1 if none
  int head_top = -1;               // the head's first child point (the top of the head), -1 if none
  double fps = 0;                  // frames per second of `points`
  int64_t frames = 0;
  std::vector<Vec3> points;  // (frames, points) world positions, cm
  std::vector<Vec3> facing;  // (frames) unit direction the head faces (the rest forward, rotated with the head)

  // The figure's frame, from the first frame: up is +Y (the BVH convention); left points from
  // the right-side points' mean to the left-side points' mean, made horizontal (or, without side
  // names, along the widest horizontal spread); forward = left × up.
  Vec3 up = Vec3::UnitY(), left = Vec3::UnitX(), forward = Vec3::UnitZ();

  int num_points() const { return static_cast<int>(names.size()); }
  const Vec3* frame(int64_t t) const { return points.data() + t * num_points(); }
  double seconds() const { return frames / fps; }
};

// Forward kinematics (data/motion.hpp) of every frame of `bvh`, at the file's rate.
Figure figure_from_bvh(const Bvh& bvh, const std::string& label);

DG_NAMESPACE_END
