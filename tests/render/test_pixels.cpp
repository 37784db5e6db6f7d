// Known poses drawn and read back pixel by pixel: bones where the camera puts them, in their
// side's colour, the nearer side on top, and the background everywhere else.
#include <catch2/catch.hpp>

#include "render/canvas.hpp"
#include "render/scene.hpp"
#include "render_fixture.hpp"

using namespace dg;

namespace {

using Rgb = std::array<uint8_t, 3>;

int point(const Figure& f, const std::string& name) {
  for (int i = 0; i < f.num_points(); ++i)
    if (f.names[i] == name) return i;
  FAIL("no point " << name);
  return -1;
}

Rgb pixel_at(const Canvas& c, const View::Screen& s) {
  return c.rgb(static_cast<int>(std::lround(s.x)), static_cast<int>(std::lround(s.y)));
}

int distance(const Rgb& a, const Rgb& b) {
  return std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2]);
}

std::string str(const Rgb& c) {
  return "(" + std::to_string(c[0]) + ", " + std::to_string(c[1]) + ", " + std::to_string(c[2]) + ")";
}

// Blue-ish like the left side's colour, orange-ish like the right side's.
bool bluish(const Rgb& c) { return c[2] > c[0] + 40; }
bool orangeish(const Rgb& c) { return c[0] > c[2] + 60; }

struct Drawn {
  Figure figure;
  SceneLayout layout;
  Canvas canvas{640, 360};
  Drawn(const Bvh& bvh, double seconds)
      : figure(figure_from_bvh(bvh, "tpose")),
        layout(layout_scene({&figure}, {ViewSide::Front, ViewSide::Side}, Rect{0, 0, 640, 360})) {
    draw_scene(canvas, layout, {&figure}, seconds);
  }
  const View& front() const { return layout.views[0][0]; }
  const View& side() const { return layout.views[0][1]; }
  Vec3 at(int64_t t, const std::string& name) const { return figure.frame(t)[point(figure, name)]; }
};

}  // namespace

TEST_CASE("pixels: a T-pose from the front: left arm blue on screen right, right arm orange, background around",
          "[render]") {
  const Drawn d(dgtest::tpose_bvh(), 0);
  const View& v = d.front();
  REQUIRE(v.panel.x < 320);  // one figure: front on the left, side on the right
  REQUIRE(d.side().panel.x >= 320);
  const Vec3 left_mid = (d.at(0, "LeftArm") + d.at(0, "LeftHand")) / 2;
  const Vec3 right_mid = (d.at(0, "RightArm") + d.at(0, "RightHand")) / 2;
  const Rgb l = pixel_at(d.canvas, v.project(left_mid)), r = pixel_at(d.canvas, v.project(right_mid));
  INFO("left arm " << str(l) << ", right arm " << str(r));
  CHECK(bluish(l));
  CHECK(orangeish(r));
  CHECK(v.project(left_mid).x > v.project(right_mid).x);
  // The spine between the hips and the neck: the centre colour (grey, neither blue nor orange).
  const Rgb spine = pixel_at(d.canvas, v.project((d.at(0, "Spine") + d.at(0, "Neck")) / 2));
  INFO("spine " << str(spine));
  CHECK(distance(spine, panel_colour()) > 150);
  CHECK(!bluish(spine));
  CHECK(!orangeish(spine));
  // Empty space: well above the arms beside the head, and outside the panels.
  for (const Vec3& empty : {Vec3(35, 175, 0), Vec3(-35, 175, 0), Vec3(35, 120, 0)}) {
    const Rgb c = pixel_at(d.canvas, v.project(empty));
    INFO("at (" << empty.x() << ", " << empty.y() << ") " << str(c));
    CHECK(c == panel_colour());
  }
  CHECK(d.canvas.rgb(1, 180) == canvas_colour());
  CHECK(d.canvas.rgb(320, 180) == canvas_colour());  // the gap between the two panels
}

TEST_CASE("pixels: raising the left arm moves its pixels up and leaves the T-pose place empty", "[render]") {
  const Bvh bvh = dgtest::tpose_bvh(2, 30, [](int k) { return k == 1 ? 90.0 : 0.0; });
  const Drawn before(bvh, 0.0), after(bvh, 1 / 30.0);
  const Vec3 tpose_mid = (before.at(0, "LeftArm") + before.at(0, "LeftHand")) / 2;  // (35, 145, 0)
  // Three quarters up the raised arm, above the head: (10, 182.5, 0).
  const Vec3 raised_mid = 0.25 * after.at(1, "LeftArm") + 0.75 * after.at(1, "LeftHand");
  const View& v = before.front();  // both frames share one camera (fitted to the whole motion)
  CHECK(bluish(pixel_at(before.canvas, v.project(tpose_mid))));
  CHECK(pixel_at(before.canvas, v.project(raised_mid)) == panel_colour());
  CHECK(bluish(pixel_at(after.canvas, v.project(raised_mid))));
  CHECK(pixel_at(after.canvas, v.project(tpose_mid)) == panel_colour());
  // The right arm did not move.
  const Vec3 right_mid = (before.at(0, "RightArm") + before.at(0, "RightHand")) / 2;
  CHECK(orangeish(pixel_at(after.canvas, v.project(right_mid))));
}

TEST_CASE("pixels: from the right side the near right arm is on top, the far left hand hidden, far bones paler",
          "[render]") {
  const Drawn d(dgtest::tpose_bvh(), 0);
  const View& v = d.side();
  const View::Screen rh = v.project(d.at(0, "RightHand")), lh = v.project(d.at(0, "LeftHand"));
  // The raised camera sees the far (left) hand higher on screen than the near one.
  CHECK(lh.y < rh.y - 5);
  CHECK(std::abs(lh.x - rh.x) < 1e-6);
  CHECK(rh.depth > lh.depth);
  const Rgb near = pixel_at(d.canvas, rh), far = pixel_at(d.canvas, lh);
  INFO("right hand " << str(near) << ", left hand " << str(far));
  CHECK(orangeish(near));
  // The left hand lies straight behind the neck, which is nearer: grey, not blue.
  CHECK(!bluish(far));
  CHECK(distance(far, panel_colour()) > 150);
  // Farther bones are faded toward the panel: the right leg (nearer than the spine, farther than
  // the right arm) is paler than the right arm, in the same colour.
  const Rgb arm = pixel_at(d.canvas, v.project((d.at(0, "RightArm") + d.at(0, "RightHand")) / 2));
  const Rgb leg = pixel_at(d.canvas, v.project((d.at(0, "RightUpLeg") + d.at(0, "RightFoot")) / 2));
  INFO("right arm " << str(arm) << ", right leg " << str(leg));
  CHECK(orangeish(arm));
  CHECK(orangeish(leg));
  CHECK(distance(leg, panel_colour()) < distance(arm, panel_colour()) - 25);
  // In front of the chest and behind the back: nothing.
  for (double dz : {40.0, -40.0}) {
    const Rgb c = pixel_at(d.canvas, v.project(Vec3(0, 140, dz)));
    INFO("dz " << dz << ": " << str(c));
    CHECK(c == panel_colour());
  }
}

TEST_CASE("pixels: the floor lies under the feet and the shadow on it", "[render]") {
  const Drawn d(dgtest::tpose_bvh(), 0);
  const View& v = d.front();
  // A floor point between grid lines, beside the feet: the floor colour, not the panel.
  const Rgb floor = pixel_at(d.canvas, v.project(Vec3(-37, 10, 25)));
  INFO("floor " << str(floor));
  CHECK(floor != panel_colour());
  CHECK(distance(floor, panel_colour()) < 40);
  // Below the arms on the floor: their shadow, darker than the floor.
  const Rgb shadow = pixel_at(d.canvas, v.project(Vec3(40, 10, 0)));
  INFO("shadow " << str(shadow));
  CHECK(shadow[0] + shadow[1] + shadow[2] < floor[0] + floor[1] + floor[2] - 20);
}
