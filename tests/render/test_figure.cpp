// Figures from BVH: world positions by forward kinematics, body sides from names, the figure's
// axes and the head's facing; cameras: orientation and fitting.
#include <catch2/catch.hpp>

#include "render/figure.hpp"
#include "render/view.hpp"
#include "render_fixture.hpp"

using namespace dg;

namespace {
int point(const Figure& f, const std::string& name) {
  for (int i = 0; i < f.num_points(); ++i)
    if (f.names[i] == name) return i;
  FAIL("no point " << name);
  return -1;
}
void check_near(const Vec3& a, const Vec3& b, double tol = 1e-6) {
  INFO("got (" << a.x() << ", " << a.y() << ", " << a.z() << "), want (" << b.x() << ", " << b.y() << ", " << b.z() << ")");
  CHECK((a - b).norm() < tol);
}
}  // namespace

TEST_CASE("side_from_name reads the usual left/right conventions", "[render]") {
  CHECK(side_from_name("LeftHandIndex1") == BodySide::Left);
  CHECK(side_from_name("RightUpLeg") == BodySide::Right);
  CHECK(side_from_name("upperarm_l") == BodySide::Left);
  CHECK(side_from_name("thigh.R") == BodySide::Right);
  CHECK(side_from_name("L_Wrist") == BodySide::Left);
  CHECK(side_from_name("lShldr") == BodySide::Left);
  CHECK(side_from_name("rThigh") == BodySide::Right);
  CHECK(side_from_name("Spine2") == BodySide::Centre);
  CHECK(side_from_name("Head") == BodySide::Centre);
}

TEST_CASE("figure_from_bvh: joints and End Sites in world space, sides, head and axes", "[render]") {
  // Frame 1 raises the left arm by 90 degrees about Z (from +X to +Y).
  const Figure f = figure_from_bvh(dgtest::tpose_bvh(2, 30, [](int k) { return k == 1 ? 90.0 : 0.0; }), "t");
  REQUIRE(f.frames == 2);
  CHECK(f.fps == Approx(30));
  REQUIRE(f.num_points() == 12 + 5);  // 12 joints + 5 End Sites
  const int lhand = point(f, "LeftHand"), lend = point(f, "LeftHand/end"), rhand = point(f, "RightHand");
  check_near(f.frame(0)[lhand], Vec3(60, 145, 0));
  check_near(f.frame(0)[lend], Vec3(70, 145, 0));
  check_near(f.frame(0)[rhand], Vec3(-60, 145, 0));
  check_near(f.frame(1)[lhand], Vec3(10, 195, 0));
  check_near(f.frame(1)[lend], Vec3(10, 205, 0));
  CHECK(f.sides[lhand] == BodySide::Left);
  CHECK(f.sides[lend] == BodySide::Left);  // inherited from its joint
  CHECK(f.sides[rhand] == BodySide::Right);
  CHECK(f.sides[point(f, "Neck")] == BodySide::Centre);
  CHECK(f.head == point(f, "Head"));
  CHECK(f.head_top == point(f, "Head/end"));
  check_near(f.up, Vec3(0, 1, 0));
  check_near(f.left, Vec3(1, 0, 0));
  check_near(f.forward, Vec3(0, 0, 1));
  check_near(f.facing[0], Vec3(0, 0, 1));
}

TEST_CASE("figure_from_bvh: a figure turned about the vertical gets its own front", "[render]") {
  // Hips Yrotation 90: the rest left (+X) becomes -Z and the face turns to +X.
  std::string text = dgtest::tpose_bvh_text(1, 30, [](int) { return 0.0; });
  const size_t at = text.find("0 100 0 0 0 0");
  text.replace(at, 13, "0 100 0 0 90 0");
  const Figure f = figure_from_bvh(parse_bvh(text, "turned.bvh"), "turned");
  check_near(f.left, Vec3(0, 0, -1));
  check_near(f.forward, Vec3(1, 0, 0));
  check_near(f.facing[0], Vec3(1, 0, 0));
}

TEST_CASE("views: front shows the figure's left on screen right, side its forward and fitting keeps every frame inside",
          "[render]") {
  const Figure f = figure_from_bvh(dgtest::tpose_bvh(2, 30, [](int k) { return k == 1 ? 90.0 : 0.0; }), "t");
  View front = orient_view(f, ViewSide::Front), side = orient_view(f, ViewSide::Side);
  check_near(front.right, f.left);
  check_near(side.right, f.forward);
  CHECK(front.toward.dot(f.forward) > 0.9);  // the front camera is in front of the figure
  CHECK(side.toward.dot(-f.left) > 0.9);     // the side camera at its right
  CHECK(front.up.dot(f.up) > 0.9);
  CHECK(front.ground == Approx(10));  // the lowest point: the feet at 100 - 90
  const Rect panel{100, 50, 300, 200};
  const double scale = fit_scale(f, front, panel, 10);
  place_view(f, front, panel, scale);
  int touching = 0;
  for (int64_t t = 0; t < f.frames; ++t)
    for (int i = 0; i < f.num_points(); ++i) {
      const View::Screen s = front.project(f.frame(t)[i]);
      CHECK(s.x >= panel.x + 10 - 1e-6);
      CHECK(s.x <= panel.x + panel.w - 10 + 1e-6);
      CHECK(s.y >= panel.y + 10 - 1e-6);
      CHECK(s.y <= panel.y + panel.h - 10 + 1e-6);
      touching += std::abs(s.y - (panel.y + 10)) < 1e-6;  // the raised hand's End Site is the top
    }
  CHECK(touching >= 1);
  // Screen right is the figure's left: the left hand is right of the right hand.
  CHECK(front.project(f.frame(0)[point(f, "LeftHand")]).x > front.project(f.frame(0)[point(f, "RightHand")]).x);
}
