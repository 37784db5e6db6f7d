#include "render/view.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

DG_NAMESPACE_BEGIN

namespace {

struct Box {
  double u0 = std::numeric_limits<double>::infinity(), u1 = -u0, v0 = u0, v1 = -u0;
};

// The (right, up) extent of every point of every frame, and of the floor under them.
Box bounding_box(const Figure& f, const View& view) {
  Box b;
  const int64_t n = f.frames * f.num_points();
  for (int64_t i = 0; i < n; ++i) {
    for (const Vec3& p : {f.points[i], view.on_ground(f.points[i], f.up)}) {
      const double u = p.dot(view.right), v = p.dot(view.up);
      b.u0 = std::min(b.u0, u), b.u1 = std::max(b.u1, u);
      b.v0 = std::min(b.v0, v), b.v1 = std::max(b.v1, v);
    }
  }
  return b;
}

double lowest_point(const Figure& f) {
  double low = std::numeric_limits<double>::infinity();
  for (const Vec3& p : f.points) low = std::min(low, p.dot(f.up));
  return low;
}

}  // namespace

View orient_view(const Figure& f, ViewSide side, double elevation_deg) {
  View v;
  v.side = side;
  // Horizontal direction from the figure toward the camera.
  const Vec3 to_camera = side == ViewSide::Front ? f.forward : Vec3(-f.left);
  v.right = side == ViewSide::Front ? f.left : f.forward;
  const double e = elevation_deg * M_PI / 180;
  v.toward = std::cos(e) * to_camera + std::sin(e) * f.up;
  v.up = std::cos(e) * f.up - std::sin(e) * to_camera;
  v.ground = lowest_point(f);
  return v;
}

double fit_scale(const Figure& f, const View& view, const Rect& panel, double margin) {
  const Box b = bounding_box(f, view);
  const double w = std::max(b.u1 - b.u0, 1.0), h = std::max(b.v1 - b.v0, 1.0);
  return std::max(1e-6, std::min((panel.w - 2 * margin) / w, (panel.h - 2 * margin) / h));
}

void place_view(const Figure& f, View& view, const Rect& panel, double scale) {
  const Box b = bounding_box(f, view);
  view.panel = panel;
  view.scale = scale;
  view.cx = (b.u0 + b.u1) / 2;
  view.cy = (b.v0 + b.v1) / 2;
}

std::string view_name(ViewSide side) { return side == ViewSide::Front ? "front" : "side (from the right)"; }

DG_NAMESPACE_END
