// The rotation library against closed-form cases.
#include <catch2/catch.hpp>

#include <cmath>

#include "data/rotation.hpp"
#include "tensor/error.hpp"

using namespace dg;

namespace {
constexpr double kPi = M_PI;

void check_quat(const Quat& a, const Quat& b, double tol = 1e-12) {
  CHECK(a.w == Approx(b.w).margin(tol));
  CHECK(a.x == Approx(b.x).margin(tol));
  CHECK(a.y == Approx(b.y).margin(tol));
  CHECK(a.z == Approx(b.z).margin(tol));
}
void check_vec(const Vec3& a, const Vec3& b, double tol = 1e-12) {
  CHECK((a - b).cwiseAbs().maxCoeff() <= tol);
}
void check_mat(const Mat3& a, const Mat3& b, double tol = 1e-12) {
  CHECK((a - b).cwiseAbs().maxCoeff() <= tol);
}
// Same rotation (q and −q are equal rotations).
void check_same_rotation(const Quat& a, const Quat& b, double tol = 1e-12) {
  CHECK(std::abs(std::abs(dot(a, b)) - 1.0) <= tol);
}
}  // namespace

TEST_CASE("Hamilton product of the basis quaternions") {
  const Quat i{0, 1, 0, 0}, j{0, 0, 1, 0}, k{0, 0, 0, 1};
  check_quat(i * j, k);
  check_quat(j * k, i);
  check_quat(k * i, j);
  check_quat(j * i, -k);
  check_quat(i * i, {-1, 0, 0, 0});
  check_quat(i * j * k, {-1, 0, 0, 0});
  check_quat(inverse(Quat{2, 0, 0, 0}), {0.5, 0, 0, 0});
  CHECK_THROWS_AS(normalized(Quat{0, 0, 0, 0}), Error);
}

TEST_CASE("quaternion rotation of vectors and composition order") {
  const Quat rz = quat_from_axis_angle(Vec3::UnitZ(), kPi / 2), rx = quat_from_axis_angle(Vec3::UnitX(), kPi / 2);
  check_vec(rotate(rz, Vec3::UnitX()), Vec3::UnitY());
  check_vec(rotate(rx, Vec3::UnitY()), Vec3::UnitZ());
  // (rz ⊗ rx)·v = rz·(rx·v): x first, then z.
  check_vec(rotate(rz * rx, Vec3::UnitY()), rotate(rz, rotate(rx, Vec3::UnitY())));
  check_vec(rotate(rz * rx, Vec3::UnitY()), Vec3::UnitZ());
  check_vec(rotate(conjugate(rz), Vec3::UnitY()), Vec3::UnitX());
  // The matrix form acts on column vectors the same way.
  check_vec(quat_to_matrix(rz * rx) * Vec3(1, 2, 3), rotate(rz * rx, Vec3(1, 2, 3)));
}

TEST_CASE("axis rotation matrices and the quaternion to matrix conversion") {
  Mat3 rx90;
  rx90 << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  check_mat(axis_rotation(Axis::X, kPi / 2), rx90);
  check_mat(quat_to_matrix(axis_quat(Axis::X, kPi / 2)), rx90);
  Mat3 ry90;
  ry90 << 0, 0, 1, 0, 1, 0, -1, 0, 0;
  check_mat(quat_to_matrix(axis_quat(Axis::Y, kPi / 2)), ry90);
  Mat3 rz90;
  rz90 << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  check_mat(quat_to_matrix(axis_quat(Axis::Z, kPi / 2)), rz90);
}

TEST_CASE("matrix to quaternion is exact on every branch, including half turns") {
  const Vec3 axes[] = {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ(), Vec3(1, 1, 0).normalized(),
                       Vec3(1, -2, 3).normalized()};
  for (const Vec3& axis : axes)
    for (double angle : {0.0, 0.3, 1.5, 2.9, kPi, -2.0}) {
      const Quat q = quat_from_axis_angle(axis, angle);
      const Quat back = matrix_to_quat(quat_to_matrix(q));
      check_same_rotation(back, q, 1e-12);
      CHECK(norm(back) == Approx(1.0).margin(1e-14));
      CHECK(back.w >= 0);
    }
  // A half turn about X has trace −1: the x branch, q = (0, 1, 0, 0).
  check_same_rotation(matrix_to_quat(axis_rotation(Axis::X, kPi)), {0, 1, 0, 0});
}

TEST_CASE("Euler angles in all six orders round-trip and compose in channel order") {
  const Vec3 angles(0.4, -0.7, 1.1);
  for (const char* name : {"xyz", "xzy", "yxz", "yzx", "zxy", "zyx"}) {
    const EulerOrder o = EulerOrder::parse(name);
    CHECK(o.str() == name);
    const Mat3 m = euler_to_matrix(angles, o);
    // R = R_a·R_b·R_c, by definition.
    check_mat(m, axis_rotation(o.axes[0], angles[0]) * axis_rotation(o.axes[1], angles[1]) *
                     axis_rotation(o.axes[2], angles[2]));
    check_mat(quat_to_matrix(euler_to_quat(angles, o)), m);
    check_vec(matrix_to_euler(m, o), angles, 1e-12);
    check_vec(quat_to_euler(euler_to_quat(angles, o), o), angles, 1e-12);
  }
  // Gimbal lock: the middle angle at 90°; the matrix is still reproduced.
  for (const char* name : {"xyz", "zyx", "yzx"}) {
    const EulerOrder o = EulerOrder::parse(name);
    const Mat3 m = euler_to_matrix(Vec3(0.3, kPi / 2, 0.2), o);
    check_mat(euler_to_matrix(matrix_to_euler(m, o), o), m, 1e-9);
  }
  // The closed form ZeroEGGS uses for zyx: z = atan2(2(wz + xy), 1 − 2(y² + z²)), ...
  const Quat q = normalized(Quat{0.9, 0.1, -0.3, 0.2});
  const Vec3 e = quat_to_euler(q, EulerOrder::parse("zyx"));
  CHECK(e[0] == Approx(std::atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))).margin(1e-14));
  CHECK(e[1] == Approx(std::asin(2 * (q.w * q.y - q.z * q.x))).margin(1e-14));
  CHECK(e[2] == Approx(std::atan2(2 * (q.w * q.x + q.y * q.z), 1 - 2 * (q.x * q.x + q.y * q.y))).margin(1e-14));
  CHECK_THROWS_AS(EulerOrder::parse("zzx"), Error);
  CHECK_THROWS_AS(EulerOrder::parse("xy"), Error);
}

TEST_CASE("log and exp: half the rotation vector, the small-angle cut-off, inverses of each other") {
  const Quat q = quat_from_axis_angle(Vec3(0, 0.6, 0.8), 1.2);
  check_vec(quat_log(q), Vec3(0, 0.6, 0.8) * 0.6, 1e-14);
  check_same_rotation(quat_exp(quat_log(q)), q, 1e-14);
  check_quat(quat_exp(Vec3(0.1, -0.2, 0.3)), quat_from_axis_angle(Vec3(0.1, -0.2, 0.3).normalized(), 2 * std::sqrt(0.14)),
             1e-14);
  // Below |v| = 1e-5 log returns the vector part itself and exp (1, v).
  const Quat tiny{1, 1e-7, 0, 0};
  check_vec(quat_log(tiny), Vec3(1e-7, 0, 0), 0);
  check_quat(quat_exp(Vec3(1e-7, 0, 0)), {1, 1e-7, 0, 0}, 0);
  check_vec(quat_log(Quat::identity()), Vec3::Zero(), 0);
}

TEST_CASE("slerp follows the shorter arc at constant speed") {
  const Quat a = Quat::identity(), b = quat_from_axis_angle(Vec3::UnitZ(), kPi / 2);
  check_quat(slerp(a, b, 0.5), quat_from_axis_angle(Vec3::UnitZ(), kPi / 4));
  check_quat(slerp(a, b, 0.25), quat_from_axis_angle(Vec3::UnitZ(), kPi / 8));
  check_quat(slerp(a, -b, 0.5), quat_from_axis_angle(Vec3::UnitZ(), kPi / 4));  // −b is the same rotation
  check_quat(slerp(a, b, 0.0), a);
  check_same_rotation(slerp(a, b, 1.0), b);
  // Nearly equal rotations take the normalised-linear path without dividing by sin θ ≈ 0.
  const Quat c = quat_from_axis_angle(Vec3::UnitX(), 1e-9);
  check_same_rotation(slerp(a, c, 0.5), quat_from_axis_angle(Vec3::UnitX(), 5e-10));
  check_quat(nlerp(a, b, 0.5), quat_from_axis_angle(Vec3::UnitZ(), kPi / 4));
}

TEST_CASE("6-D form and Gram-Schmidt reconstruction") {
  const Quat rz = quat_from_axis_angle(Vec3::UnitZ(), kPi / 2);
  const std::array<double, 6> six = quat_to_6d(rz);
  const std::array<double, 6> want = {0, 1, 0, -1, 0, 0};
  for (int i = 0; i < 6; ++i) CHECK(six[i] == Approx(want[i]).margin(1e-15));
  check_mat(matrix_from_6d(six.data()), quat_to_matrix(rz), 1e-15);
  // Not orthonormal: the first column keeps its direction, the second is made perpendicular.
  const double skew[6] = {2, 0, 0, 1, 1, 0};
  check_mat(matrix_from_6d(skew), Mat3::Identity(), 1e-15);
  // Degenerate input gives a rotation, not NaN.
  for (const std::array<double, 6>& bad : {std::array<double, 6>{1, 0, 0, 2, 0, 0}, std::array<double, 6>{0, 0, 0, 0, 0, 0}}) {
    const Mat3 m = matrix_from_6d(bad.data());
    CHECK(m.allFinite());
    check_mat(m.transpose() * m, Mat3::Identity(), 1e-12);
    CHECK(m.determinant() == Approx(1.0));
  }
}

TEST_CASE("quat_between, yaw about Y and unroll") {
  check_quat(quat_between(Vec3::UnitZ(), Vec3::UnitX()), quat_from_axis_angle(Vec3::UnitY(), kPi / 2), 1e-15);
  check_vec(rotate(quat_between(Vec3(0, 0, 2), Vec3(1, 0, 1)), Vec3::UnitZ()), Vec3(1, 0, 1).normalized(), 1e-15);
  // Opposite directions: a half turn about Y for +Z.
  check_same_rotation(quat_between(Vec3::UnitZ(), -Vec3::UnitZ()), {0, 0, 1, 0});
  Quat seq[3] = {Quat::identity(), -quat_from_axis_angle(Vec3::UnitX(), 0.1), quat_from_axis_angle(Vec3::UnitX(), 0.2)};
  unroll(seq, 3);
  CHECK(seq[1].w > 0);
  CHECK(seq[2].w > 0);
}
