// Where a figure appears on screen: an orthographic camera looking at it from the front or from
// its right side, raised a little so the ground grid reads as a floor, scaled and centred so the
// figure's whole motion (its bounding box over all frames) fits a panel.
#pragma once
#include <string>
#include <vector>

#include "render/figure.hpp"

DG_NAMESPACE_BEGIN

enum class ViewSide { Front, Side };

struct Rect {
  double x = 0, y = 0, w = 0, h = 0;  // pixels, y down
};

struct View {
  ViewSide side = ViewSide::Front;
  Rect panel;             // where it is drawn
  Vec3 right, up, toward;  // world directions of screen right, screen up and toward the camera
  double scale = 1;        // pixels per cm
  double cx = 0, cy = 0;   // the world point at the panel's centre, in (right, up) coordinates
  double ground = 0;       // height of the floor (the lowest point of the motion), cm

  struct Screen {
    double x, y, depth;  // pixels (y down); depth grows toward the camera, cm
  };
  Screen project(const Vec3& p) const {
    const double u = p.dot(right) - cx, v = p.dot(up) - cy;
    return {panel.x + panel.w / 2 + scale * u, panel.y + panel.h / 2 - scale * v, p.dot(toward)};
  }
  // The floor point below p.
  Vec3 on_ground(const Vec3& p, const Vec3& world_up) const { return p - (p.dot(world_up) - ground) * world_up; }
};

// The camera orientation for one side of a figure: front looks along -forward (the figure's
// left on screen right), side looks from the figure's right (its forward on screen right);
// both are raised by `elevation_deg`.
View orient_view(const Figure& figure, ViewSide side, double elevation_deg = 12);

// The largest scale (pixels per cm) at which every frame of `figure` fits `panel` under `view`'s
// orientation, leaving `margin` pixels free on each side.
double fit_scale(const Figure& figure, const View& view, const Rect& panel, double margin);

// Places `view` in `panel` at `scale`, centred on the figure's bounding box over all frames.
void place_view(const Figure& figure, View& view, const Rect& panel, double scale);

// A readable name for the view ("front", "side (from the right)").
std::string view_name(ViewSide side);

DG_NAMESPACE_END
