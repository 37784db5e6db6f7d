// One picture of one or more figures at one moment: for each figure a column (or, with a single
// figure, a row) of panels, one per view, a title with the figures' labels and a footer with the
// frame counter and time. All panels share one scale, so motions compare at their true sizes.
#pragma once
#include <array>
#include <vector>

#include "render/canvas.hpp"
#include "render/figure.hpp"
#include "render/view.hpp"

DG_NAMESPACE_BEGIN

// How one figure is drawn, fixed for the whole motion.
struct FigureStyle {
  double height = 0;                 // cm, the first frame's vertical extent
  std::vector<double> bone_width;    // (points) cm, of the bone from the point's parent; 0 = not drawn
  std::vector<bool> joint_disc;      // (points) whether the point gets a disc
  double head_radius = 0;            // cm
  double grid_spacing = 0;           // cm between floor lines
  double grid_a0 = 0, grid_a1 = 0;   // floor extent along the figure's left axis, cm
  double grid_b0 = 0, grid_b1 = 0;   // and along its forward axis
};

struct SceneLayout {
  Rect region;  // the part of the canvas it covers
  Rect header, footer;
  std::vector<std::vector<View>> views;  // (figures, views)
  std::vector<FigureStyle> styles;       // (figures)
};

// Lays out `figures` (all non-empty) with `sides` (e.g. {Front, Side}) inside `region`.
SceneLayout layout_scene(const std::vector<const Figure*>& figures, const std::vector<ViewSide>& sides,
                         const Rect& region);

// The frame of `figure` shown at `seconds`: the nearest one, held at the last after the end.
int64_t frame_at(const Figure& figure, double seconds);

// Draws the scene at `seconds` into `canvas`. The counter counts frames of the first figure.
// It is the background (panels, floors, view names, legend: the same in every frame) and then
// the moment (shadows, figures, labels, counter), so a video draws the background once.
void draw_scene_background(Canvas& canvas, const SceneLayout& layout, const std::vector<const Figure*>& figures);
void draw_scene_moment(Canvas& canvas, const SceneLayout& layout, const std::vector<const Figure*>& figures,
                       double seconds);
void draw_scene(Canvas& canvas, const SceneLayout& layout, const std::vector<const Figure*>& figures, double seconds);

// The palette, for tests and documents: background of the canvas, inside a panel, and the
// body sides' bone colours (left blue, right orange, centre slate).
std::array<uint8_t, 3> canvas_colour();
std::array<uint8_t, 3> panel_colour();
std::array<uint8_t, 3> side_colour(BodySide side);

DG_NAMESPACE_END
