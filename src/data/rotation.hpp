// A small rotation library for motion data: quaternions (w, x, y, z; Hamilton product), rotation
// matrices acting on column vectors, Euler angles in any of the six Tait–Bryan orders, the 6-D
// "two columns" form, log/exp and slerp. Everything is double precision.
//
// Conventions follow SPEC §5: an Euler triple (a, b, c) in order "zyx" means the rotation
// R_z(a)·R_y(b)·R_x(c) (intrinsic, composed in channel order, as BVH files mean it).
//
// Several formulas are written in the exact form the ZeroEGGS reference uses, because the
// reference applies them to quaternions that are not of unit length (after smoothing) and
// conformance needs the same numbers there: rotate() is v + w·t + u×t with t = 2·u×v, and
// quat_to_matrix() is the "1 − 2(y² + z²)" form. For unit quaternions both are exact rotations.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

struct Quat {
  double w = 1, x = 0, y = 0, z = 0;
  static Quat identity() { return {}; }
  Vec3 vec() const { return {x, y, z}; }
};

// Hamilton product: (a*b) rotates by b, then by a. Inline: it is in the inner loop of FK.
inline Quat operator*(const Quat& a, const Quat& b) {
  return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,  //
          a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,  //
          a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,  //
          a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}
inline Quat operator-(const Quat& q) { return {-q.w, -q.x, -q.y, -q.z}; }
inline Quat conjugate(const Quat& q) { return {q.w, -q.x, -q.y, -q.z}; }  // the inverse of a unit quaternion
inline double dot(const Quat& a, const Quat& b) { return a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z; }
inline double norm(const Quat& q) { return std::sqrt(dot(q, q)); }
Quat normalized(const Quat& q);  // a zero quaternion is a dg::Error (never NaN)
Quat inverse(const Quat& q);     // conjugate / |q|²
// The representative with w > 0 (ZeroEGGS' quat.abs: w == 0 is flipped as well).
inline Quat positive_w(const Quat& q) { return q.w > 0 ? q : -q; }

// q·v·q⁻¹ for a unit q, computed as v + w·t + u×t with t = 2·(u×v), u = (x, y, z).
inline Vec3 rotate(const Quat& q, const Vec3& v) {
  const Vec3 u = q.vec();
  const Vec3 t = 2.0 * u.cross(v);
  return v + q.w * t + u.cross(t);
}

Quat quat_from_axis_angle(const Vec3& unit_axis, double radians);
// The shortest-arc rotation taking direction `from` to `to` (not necessarily unit vectors);
// opposite directions give a half turn about an axis perpendicular to `from`.
Quat quat_between(const Vec3& from, const Vec3& to);

// Matrices. quat_to_matrix(q) equals the rotation matrix of q for a unit q.
Mat3 quat_to_matrix(const Quat& q);
// Any proper rotation matrix (or a near one) to a unit quaternion: Shepperd's method, taking the
// branch with the largest diagonal term so that no division by a small number occurs.
Quat matrix_to_quat(const Mat3& m);

// Euler angles. An order is three distinct axes, e.g. "zyx" (case-insensitive).
enum class Axis { X = 0, Y = 1, Z = 2 };
struct EulerOrder {
  std::array<Axis, 3> axes{Axis::Z, Axis::Y, Axis::X};
  static EulerOrder parse(std::string_view text);  // dg::Error unless a permutation of xyz
  std::string str() const;                          // "zyx"
  bool operator==(const EulerOrder&) const = default;
};
Mat3 axis_rotation(Axis axis, double radians);
Quat axis_quat(Axis axis, double radians);
Quat euler_to_quat(const Vec3& radians, EulerOrder order);  // q_a ⊗ q_b ⊗ q_c
Mat3 euler_to_matrix(const Vec3& radians, EulerOrder order);
// Inverse of euler_to_matrix with the middle angle in [−π/2, π/2] (its sine clamped to [−1, 1]).
Vec3 matrix_to_euler(const Mat3& m, EulerOrder order);
// quat_to_matrix then matrix_to_euler; for order zyx this is exactly ZeroEGGS' to_euler.
Vec3 quat_to_euler(const Quat& q, EulerOrder order);

// log/exp of unit quaternions: log(q) = (θ/2)·axis. As in ZeroEGGS, |v| < eps returns v itself
// (log) and exp uses cos/sinc with the same cut-off.
Vec3 quat_log(const Quat& q, double eps = 1e-5);
Quat quat_exp(const Vec3& v, double eps = 1e-5);

// Spherical linear interpolation along the shorter arc; t = 0 gives a, t = 1 gives ±b.
Quat slerp(const Quat& a, Quat b, double t);
// Normalised linear interpolation along the shorter arc.
Quat nlerp(const Quat& a, Quat b, double t);

// 6-D form: the first two columns of the rotation matrix, q·(1,0,0) then q·(0,1,0).
std::array<double, 6> quat_to_6d(const Quat& q);
// Gram–Schmidt keeping the first column: x̂ = a/|a|, ẑ = (a×b)/|a×b|, ŷ = ẑ×x̂ (columns x̂ ŷ ẑ).
// Degenerate input (a = 0 or a ∥ b) is completed with an arbitrary perpendicular, not NaN.
Mat3 matrix_from_6d(const double* six);

// Makes a time series of quaternions continuous (flips q[t] when dot(q[t], q[t-1]) < 0), as is
// needed before interpolating them. `stride` is the distance between consecutive frames.
void unroll(Quat* q, int64_t frames, int64_t stride = 1);

DG_NAMESPACE_END
