// BVH motion-capture files: what they contain, read tolerantly and checked strictly.
//
// Tolerated, because real files do it: channel lists in any order and of any length per joint
// (3 rotations, 6 with positions, or none), End Sites, CRLF line ends, tabs, a root without
// position channels. Rejected with "file:line: message": unknown or malformed tokens, channel
// counts that disagree with the names listed, motion lines with the wrong number of values,
// fewer or more motion lines than "Frames:", NaN/inf values, a frame time <= 0.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "data/rotation.hpp"
#include "data/skeleton.hpp"

DG_NAMESPACE_BEGIN

enum class BvhChannel : uint8_t { Xposition, Yposition, Zposition, Xrotation, Yrotation, Zrotation };
const char* channel_name(BvhChannel c);
inline bool is_rotation(BvhChannel c) { return c >= BvhChannel::Xrotation; }
inline int channel_axis(BvhChannel c) { return static_cast<int>(c) % 3; }  // 0 = X, 1 = Y, 2 = Z

struct BvhJoint {
  std::string name;
  int parent = -1;  // index into Bvh::joints; -1 for the root
  Vec3 offset = Vec3::Zero();
  std::vector<BvhChannel> channels;  // in file order
  std::optional<Vec3> end_site;      // the offset of an End Site under this joint, if any
  int first_channel = 0;             // column of channels[0] in a motion row
};

struct Bvh {
  std::string source;            // where it came from, for messages (the file name)
  std::vector<BvhJoint> joints;  // file order (depth-first); End Sites are not joints
  double frame_time = 0;         // seconds, > 0
  int64_t frames = 0;
  int channels = 0;              // values per motion row (sum over joints)
  std::vector<double> motion;    // (frames, channels), row-major; positions in cm, angles in degrees

  double fps() const { return 1.0 / frame_time; }
  const double* row(int64_t t) const { return motion.data() + t * channels; }
  double* row(int64_t t) { return motion.data() + t * channels; }
  Skeleton skeleton() const;  // names, parents, OFFSETs
  // Recomputes first_channel and channels from the joints' channel lists.
  void index_channels();
};

// `source` names the text in error messages (usually the file name).
Bvh parse_bvh(std::string_view text, const std::string& source);
Bvh read_bvh(const std::string& path);
// Serialises with tab indentation, "%.6f" numbers and an End Site wherever end_site is set.
std::string format_bvh(const Bvh& bvh);
void write_bvh(const std::string& path, const Bvh& bvh);  // atomically

DG_NAMESPACE_END
