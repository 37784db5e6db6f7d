#include "data/rotation.hpp"

#include <algorithm>
#include <cctype>

#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

Quat normalized(const Quat& q) {
  const double n = norm(q);
  DG_CHECK(n > 0 && std::isfinite(n), "cannot normalise the quaternion (", q.w, ", ", q.x, ", ", q.y, ", ", q.z, ")");
  return {q.w / n, q.x / n, q.y / n, q.z / n};
}

Quat inverse(const Quat& q) {
  const double n2 = dot(q, q);
  DG_CHECK(n2 > 0, "cannot invert a zero quaternion");
  return {q.w / n2, -q.x / n2, -q.y / n2, -q.z / n2};
}

Quat quat_from_axis_angle(const Vec3& a, double radians) {
  const double s = std::sin(radians / 2);
  return {std::cos(radians / 2), s * a.x(), s * a.y(), s * a.z()};
}

Quat quat_between(const Vec3& from, const Vec3& to) {
  const Vec3 c = from.cross(to);
  Quat q{std::sqrt(from.squaredNorm() * to.squaredNorm()) + from.dot(to), c.x(), c.y(), c.z()};
  const double scale = from.norm() * to.norm();
  DG_CHECK(scale > 0, "quat_between: a direction has zero length");
  if (norm(q) > 1e-12 * scale) return normalized(q);
  // Opposite directions: a half turn about any axis perpendicular to `from`; take the one
  // built from the basis vector least aligned with it (for from = +Z this is the Y axis).
  const Vec3 f = from.cwiseAbs();
  const Vec3 e = f.x() <= f.y() && f.x() <= f.z() ? Vec3::UnitX() : (f.y() <= f.z() ? Vec3::UnitY() : Vec3::UnitZ());
  return quat_from_axis_angle(from.cross(e).normalized(), M_PI);
}

Mat3 quat_to_matrix(const Quat& q) {
  const double x2 = q.x + q.x, y2 = q.y + q.y, z2 = q.z + q.z;
  const double xx = q.x * x2, yy = q.y * y2, zz = q.z * z2;
  const double xy = q.x * y2, yz = q.y * z2, xz = q.x * z2;
  const double wx = q.w * x2, wy = q.w * y2, wz = q.w * z2;
  Mat3 m;
  m << 1.0 - (yy + zz), xy - wz, xz + wy,  //
      xy + wz, 1.0 - (xx + zz), yz - wx,   //
      xz - wy, yz + wx, 1.0 - (xx + yy);
  return m;
}

Quat matrix_to_quat(const Mat3& m) {
  const double tr = m(0, 0) + m(1, 1) + m(2, 2);
  Quat q;
  if (tr >= m(0, 0) && tr >= m(1, 1) && tr >= m(2, 2)) {
    const double w = 0.5 * std::sqrt(std::max(1.0 + tr, 0.0)), f = 0.25 / w;
    q = {w, (m(2, 1) - m(1, 2)) * f, (m(0, 2) - m(2, 0)) * f, (m(1, 0) - m(0, 1)) * f};
  } else if (m(0, 0) >= m(1, 1) && m(0, 0) >= m(2, 2)) {
    const double x = 0.5 * std::sqrt(std::max(1.0 + m(0, 0) - m(1, 1) - m(2, 2), 0.0)), f = 0.25 / x;
    q = {(m(2, 1) - m(1, 2)) * f, x, (m(0, 1) + m(1, 0)) * f, (m(0, 2) + m(2, 0)) * f};
  } else if (m(1, 1) >= m(2, 2)) {
    const double y = 0.5 * std::sqrt(std::max(1.0 - m(0, 0) + m(1, 1) - m(2, 2), 0.0)), f = 0.25 / y;
    q = {(m(0, 2) - m(2, 0)) * f, (m(0, 1) + m(1, 0)) * f, y, (m(1, 2) + m(2, 1)) * f};
  } else {
    const double z = 0.5 * std::sqrt(std::max(1.0 - m(0, 0) - m(1, 1) + m(2, 2), 0.0)), f = 0.25 / z;
    q = {(m(1, 0) - m(0, 1)) * f, (m(0, 2) + m(2, 0)) * f, (m(1, 2) + m(2, 1)) * f, z};
  }
  return positive_w(normalized(q));
}

EulerOrder EulerOrder::parse(std::string_view text) {
  DG_CHECK(text.size() == 3, "Euler order '", text, "' must be three axes such as zyx");
  EulerOrder o;
  bool seen[3] = {false, false, false};
  for (int i = 0; i < 3; ++i) {
    const char c = static_cast<char>(std::tolower(static_cast<unsigned char>(text[i])));
    DG_CHECK(c == 'x' || c == 'y' || c == 'z', "Euler order '", text, "': '", text[i], "' is not an axis");
    const int a = c - 'x';
    DG_CHECK(!seen[a], "Euler order '", text, "' repeats an axis");
    seen[a] = true;
    o.axes[i] = static_cast<Axis>(a);
  }
  return o;
}

std::string EulerOrder::str() const {
  std::string s;
  for (Axis a : axes) s += static_cast<char>('x' + static_cast<int>(a));
  return s;
}

Mat3 axis_rotation(Axis axis, double radians) {
  const double c = std::cos(radians), s = std::sin(radians);
  Mat3 m;
  switch (axis) {
    case Axis::X: m << 1, 0, 0, 0, c, -s, 0, s, c; break;
    case Axis::Y: m << c, 0, s, 0, 1, 0, -s, 0, c; break;
    case Axis::Z: m << c, -s, 0, s, c, 0, 0, 0, 1; break;
  }
  return m;
}

Quat axis_quat(Axis axis, double radians) {
  const double c = std::cos(radians / 2), s = std::sin(radians / 2);
  switch (axis) {
    case Axis::X: return {c, s, 0, 0};
    case Axis::Y: return {c, 0, s, 0};
    case Axis::Z: return {c, 0, 0, s};
  }
  return {};
}

Quat euler_to_quat(const Vec3& r, EulerOrder o) {
  return axis_quat(o.axes[0], r[0]) * (axis_quat(o.axes[1], r[1]) * axis_quat(o.axes[2], r[2]));
}

Mat3 euler_to_matrix(const Vec3& r, EulerOrder o) {
  return axis_rotation(o.axes[0], r[0]) * axis_rotation(o.axes[1], r[1]) * axis_rotation(o.axes[2], r[2]);
}

Vec3 matrix_to_euler(const Mat3& m, EulerOrder o) {
  // R = R_i(a)·R_j(b)·R_k(c). With e = +1 for the cyclic orders (xyz, yzx, zxy) and −1 otherwise:
  // m(i,k) = e·sin b, m(j,k) = −e·sin a·cos b, m(k,k) = cos a·cos b, m(i,j) = −e·cos b·sin c,
  // m(i,i) = cos b·cos c.
  const int i = static_cast<int>(o.axes[0]), j = static_cast<int>(o.axes[1]), k = static_cast<int>(o.axes[2]);
  const double e = ((j - i + 3) % 3 == 1) ? 1.0 : -1.0;
  const double b = std::asin(std::clamp(e * m(i, k), -1.0, 1.0));
  if (std::hypot(m(i, i), m(i, j)) < 1e-12) {
    // Gimbal lock (cos b = 0): only a ± c is defined; put it all in a.
    return {std::atan2(e * m(k, j), m(j, j)), b, 0.0};
  }
  return {std::atan2(-e * m(j, k), m(k, k)), b, std::atan2(-e * m(i, j), m(i, i))};
}

Vec3 quat_to_euler(const Quat& q, EulerOrder o) { return matrix_to_euler(quat_to_matrix(q), o); }

Vec3 quat_log(const Quat& q, double eps) {
  const Vec3 v = q.vec();
  const double len = v.norm();
  if (len < eps) return v;
  return (std::atan2(len, q.w) / len) * v;
}

Quat quat_exp(const Vec3& v, double eps) {
  const double half = v.norm();
  if (half < eps) return {1.0, v.x(), v.y(), v.z()};
  const double s = std::sin(half) / half;
  return {std::cos(half), s * v.x(), s * v.y(), s * v.z()};
}

Quat slerp(const Quat& a, Quat b, double t) {
  double d = dot(a, b);
  if (d < 0) {
    b = -b;
    d = -d;
  }
  if (d > 0.9995) return nlerp(a, b, t);  // sin θ ≈ 0: the chord and the arc coincide
  const double theta = std::acos(std::min(d, 1.0));
  const double s = std::sin(theta);
  const double wa = std::sin((1 - t) * theta) / s, wb = std::sin(t * theta) / s;
  return {wa * a.w + wb * b.w, wa * a.x + wb * b.x, wa * a.y + wb * b.y, wa * a.z + wb * b.z};
}

Quat nlerp(const Quat& a, Quat b, double t) {
  if (dot(a, b) < 0) b = -b;
  return normalized({a.w + t * (b.w - a.w), a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), a.z + t * (b.z - a.z)});
}

std::array<double, 6> quat_to_6d(const Quat& q) {
  const Vec3 c0 = rotate(q, Vec3::UnitX()), c1 = rotate(q, Vec3::UnitY());
  return {c0.x(), c0.y(), c0.z(), c1.x(), c1.y(), c1.z()};
}

Mat3 matrix_from_6d(const double* six) {
  Vec3 a(six[0], six[1], six[2]), b(six[3], six[4], six[5]);
  const double na = a.norm();
  const Vec3 x = na > 1e-12 ? Vec3(a / na) : Vec3::UnitX();
  Vec3 z = x.cross(b);
  if (z.norm() <= 1e-12 * std::max(1.0, b.norm())) {
    // b is parallel to a (or zero): complete with the basis vector least aligned with x.
    const Vec3 f = x.cwiseAbs();
    const Vec3 e = f.x() <= f.y() && f.x() <= f.z() ? Vec3::UnitX() : (f.y() <= f.z() ? Vec3::UnitY() : Vec3::UnitZ());
    z = x.cross(e);
  }
  z.normalize();
  const Vec3 y = z.cross(x);
  Mat3 m;
  m.col(0) = x;
  m.col(1) = y;
  m.col(2) = z;
  return m;
}

void unroll(Quat* q, int64_t frames, int64_t stride) {
  for (int64_t t = 1; t < frames; ++t)
    if (dot(q[t * stride], q[(t - 1) * stride]) < 0) q[t * stride] = -q[t * stride];
}

DG_NAMESPACE_END
