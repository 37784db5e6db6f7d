// A small BVH made on the spot for the render tests: a 10-joint figure (hips, spine, neck, head,
// two arms, two legs; End Sites on the head, hands and feet) standing in a T-pose, facing +Z,
// its left arm along +X. Frame k of the motion is the T-pose with the left arm raised by
// raise_deg(k) about the Z axis.
#pragma once
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>

#include "data/bvh.hpp"

namespace dgtest {

inline std::string tpose_bvh_text(int frames, double fps, const std::function<double(int)>& raise_deg) {
  std::string s =
      "HIERARCHY\n"
      "ROOT Hips\n{\n  OFFSET 0 100 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
      "  JOINT Spine\n  {\n    OFFSET 0 20 0\n    CHANNELS 3 Zrotation Yrotation Xrotation\n"
      "    JOINT Neck\n    {\n      OFFSET 0 30 0\n      CHANNELS 3 Zrotation Yrotation Xrotation\n"
      "      JOINT Head\n      {\n        OFFSET 0 10 0\n        CHANNELS 3 Zrotation Yrotation Xrotation\n"
      "        End Site\n        {\n          OFFSET 0 20 0\n        }\n      }\n    }\n"
      "    JOINT LeftArm\n    {\n      OFFSET 10 25 0\n      CHANNELS 3 Zrotation Yrotation Xrotation\n"
      "      JOINT LeftHand\n      {\n        OFFSET 50 0 0\n        CHANNELS 3 Zrotation Yrotation Xrotation\n"
      "        End Site\n        {\n          OFFSET 10 0 0\n        }\n      }\n    }\n"
      "    JOINT RightArm\n    {\n      OFFSET -10 25 0\n      CHANNELS 3 Zrotation Yrotation Xrotation\n"
      "      JOINT RightHand\n      {\n        OFFSET -50 0 0\n        CHANNELS 3 Zrotation Yrotation Xrotation\n"
      "        End Site\n        {\n          OFFSET -10 0 0\n        }\n      }\n    }\n  }\n"
      "  JOINT LeftUpLeg\n  {\n    OFFSET 10 0 0\n    CHANNELS 3 Zrotation Yrotation Xrotation\n"
      "    JOINT LeftFoot\n    {\n      OFFSET 0 -90 0\n      CHANNELS 3 Zrotation Yrotation Xrotation\n"
      "      End Site\n      {\n        OFFSET 0 0 15\n      }\n    }\n  }\n"
      "  JOINT RightUpLeg\n  {\n    OFFSET -10 0 0\n    CHANNELS 3 Zrotation Yrotation Xrotation\n"
      "    JOINT RightFoot\n    {\n      OFFSET 0 -90 0\n      CHANNELS 3 Zrotation Yrotation Xrotation\n"
      "      End Site\n      {\n        OFFSET 0 0 15\n      }\n    }\n  }\n}\n";
  char buf[64];
  std::snprintf(buf, sizeof buf, "MOTION\nFrames: %d\nFrame Time: %.9f\n", frames, 1.0 / fps);
  s += buf;
  // Channels: Hips 6, then 3 per joint: Spine Neck Head LeftArm LeftHand RightArm RightHand LeftUpLeg LeftFoot RightUpLeg RightFoot.
  for (int k = 0; k < frames; ++k) {
    s += "0 100 0 0 0 0";
    for (int j = 0; j < 11; ++j) {
      std::snprintf(buf, sizeof buf, " %.6f 0 0", j == 3 ? raise_deg(k) : 0.0);
      s += buf;
    }
    s += "\n";
  }
  return s;
}

inline dg::Bvh tpose_bvh(int frames = 1, double fps = 30, const std::function<double(int)>& raise_deg = [](int) { return 0.0; }) {
  return dg::parse_bvh(tpose_bvh_text(frames, fps, raise_deg), "tpose.bvh");
}

}  // namespace dgtest
