#include "render/scene.hpp"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "render/names.hpp"
#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

namespace {

struct Rgb {
  double r, g, b;
};
constexpr Rgb kCanvas{0.906, 0.914, 0.929};   // around the panels
constexpr Rgb kPanel{0.984, 0.984, 0.980};    // behind the figure
constexpr Rgb kFloor{0.937, 0.937, 0.925};
constexpr Rgb kGridLine{0.800, 0.800, 0.790};
constexpr Rgb kText{0.150, 0.160, 0.190};
constexpr Rgb kSubtleText{0.420, 0.430, 0.460};
constexpr Rgb kLeft{0.184, 0.435, 0.839};
constexpr Rgb kRight{0.894, 0.341, 0.180};
constexpr Rgb kCentre{0.310, 0.333, 0.392};

std::array<uint8_t, 3> bytes(const Rgb& c) {
  auto b = [](double v) { return static_cast<uint8_t>(std::lround(std::clamp(v, 0.0, 1.0) * 255)); };
  return {b(c.r), b(c.g), b(c.b)};
}
Rgb mix(const Rgb& a, const Rgb& b, double t) {
  return {a.r + (b.r - a.r) * t, a.g + (b.g - a.g) * t, a.b + (b.b - a.b) * t};
}
Rgb colour_of(BodySide s) { return s == BodySide::Left ? kLeft : s == BodySide::Right ? kRight : kCentre; }
void set(cairo_t* cr, const Rgb& c, double alpha = 1) { cairo_set_source_rgba(cr, c.r, c.g, c.b, alpha); }

bool name_has(const std::string& name, const char* what) { return lowercase(name).find(what) != std::string::npos; }

// A round number of centimetres near height / 3 for the floor grid.
double nice_spacing(double height) {
  double best = 10;
  for (double s : {10.0, 20.0, 25.0, 50.0, 100.0, 200.0, 250.0, 500.0, 1000.0})
    if (s <= height / 3) best = s;
  return best;
}

FigureStyle style_of(const Figure& f) {
  FigureStyle st;
  const int P = f.num_points();
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (int i = 0; i < P; ++i) lo = std::min(lo, f.frame(0)[i].dot(f.up)), hi = std::max(hi, f.frame(0)[i].dot(f.up));
  st.height = std::max(hi - lo, 1.0);
  const double H = st.height;
  // Hands: points below a joint named "hand"/"wrist" get thin bones and no discs, so that the
  // fingers read as a hand and do not hide the arm.
  std::vector<bool> is_hand(P, false), in_hand(P, false);
  for (int i = 0; i < P; ++i) {
    const int p = f.parents[i];
    is_hand[i] = i < P && (name_has(f.names[i], "hand") || name_has(f.names[i], "wrist")) && !(p >= 0 && is_hand[p]) &&
                 f.names[i].find("/end") == std::string::npos;
    in_hand[i] = p >= 0 && (is_hand[p] || in_hand[p]);
  }
  st.bone_width.assign(P, 0);
  st.joint_disc.assign(P, false);
  // Rest-pose bone lengths: a zero-length bone (ZeroEGGS' "...End" helpers) is not drawn.
  for (int i = 1; i < P; ++i) {
    const int p = f.parents[i];
    if (p < 0) continue;
    const double len = (f.frame(0)[i] - f.frame(0)[p]).norm();
    if (len < 1e-3 * H) continue;
    if (i == f.head_top) continue;  // the head is a disc
    if (in_hand[i]) st.bone_width[i] = f.parents[p] >= 0 && is_hand[p] ? 0.011 * H : 0.008 * H;
    else if (f.sides[i] == BodySide::Centre) st.bone_width[i] = 0.040 * H;
    else st.bone_width[i] = 0.030 * H;
    // Discs mark the limbs' joints; the trunk reads better as one continuous shape.
    st.joint_disc[i] = !in_hand[i] && f.sides[i] != BodySide::Centre;
  }
  st.joint_disc[0] = true;
  st.head_radius = 0.058 * H;

  double a0 = std::numeric_limits<double>::infinity(), a1 = -a0, b0 = a0, b1 = -a0;
  for (const Vec3& p : f.points) {
    a0 = std::min(a0, p.dot(f.left)), a1 = std::max(a1, p.dot(f.left));
    b0 = std::min(b0, p.dot(f.forward)), b1 = std::max(b1, p.dot(f.forward));
  }
  const double s = st.grid_spacing = nice_spacing(H);
  st.grid_a0 = std::floor(a0 / s - 1) * s, st.grid_a1 = std::ceil(a1 / s + 1) * s;
  st.grid_b0 = std::floor(b0 / s - 1) * s, st.grid_b1 = std::ceil(b1 / s + 1) * s;
  return st;
}

void text(cairo_t* cr, const std::string& s, double x, double y, double size, bool bold, const Rgb& c,
          double align = 0 /* 0 left, 0.5 centre, 1 right */) {
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  set(cr, c);
  cairo_move_to(cr, x - align * e.x_advance, y);
  cairo_show_text(cr, s.c_str());
}

void rounded_rect(cairo_t* cr, const Rect& r, double radius) {
  cairo_new_sub_path(cr);
  cairo_arc(cr, r.x + r.w - radius, r.y + radius, radius, -M_PI / 2, 0);
  cairo_arc(cr, r.x + r.w - radius, r.y + r.h - radius, radius, 0, M_PI / 2);
  cairo_arc(cr, r.x + radius, r.y + r.h - radius, radius, M_PI / 2, M_PI);
  cairo_arc(cr, r.x + radius, r.y + radius, radius, M_PI, 3 * M_PI / 2);
  cairo_close_path(cr);
}

void line(cairo_t* cr, const View::Screen& a, const View::Screen& b) {
  cairo_move_to(cr, a.x, a.y);
  cairo_line_to(cr, b.x, b.y);
}

void draw_floor(cairo_t* cr, const Figure& f, const FigureStyle& st, const View& v) {
  auto at = [&](double a, double b) { return v.project(a * f.left + b * f.forward + v.ground * f.up); };
  const View::Screen c[4] = {at(st.grid_a0, st.grid_b0), at(st.grid_a1, st.grid_b0), at(st.grid_a1, st.grid_b1),
                             at(st.grid_a0, st.grid_b1)};
  cairo_move_to(cr, c[0].x, c[0].y);
  for (int k = 1; k < 4; ++k) cairo_line_to(cr, c[k].x, c[k].y);
  cairo_close_path(cr);
  set(cr, kFloor);
  cairo_fill(cr);
  cairo_set_line_width(cr, 1);
  set(cr, kGridLine);
  const double s = st.grid_spacing;
  for (double a = st.grid_a0; a <= st.grid_a1 + 1e-9; a += s) line(cr, at(a, st.grid_b0), at(a, st.grid_b1));
  for (double b = st.grid_b0; b <= st.grid_b1 + 1e-9; b += s) line(cr, at(st.grid_a0, b), at(st.grid_a1, b));
  cairo_stroke(cr);
}

// The figure flattened onto the floor, in one opaque colour so that overlaps do not darken
// (a translucent group would cost a panel-sized composite per frame).
void draw_shadow(cairo_t* cr, const Figure& f, const FigureStyle& st, const View& v, const Vec3* pose) {
  set(cr, mix(kFloor, {0, 0, 0}, 0.09));
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  for (int i = 1; i < f.num_points(); ++i) {
    if (st.bone_width[i] <= 0) continue;
    cairo_set_line_width(cr, st.bone_width[i] * v.scale);
    line(cr, v.project(v.on_ground(pose[f.parents[i]], f.up)), v.project(v.on_ground(pose[i], f.up)));
    cairo_stroke(cr);
  }
}

// A shaded capsule: a dark rim, the body colour, and a highlight toward the light (top left).
void draw_bone(cairo_t* cr, const View::Screen& a, const View::Screen& b, double width, const Rgb& c) {
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  if (width < 2.5) {  // thin (fingers): one stroke
    cairo_set_line_width(cr, std::max(width, 1.0));
    set(cr, mix(c, {0, 0, 0}, 0.15));
    line(cr, a, b);
    cairo_stroke(cr);
    return;
  }
  cairo_set_line_width(cr, width + 1.5);
  set(cr, mix(c, {0, 0, 0}, 0.45));
  line(cr, a, b);
  cairo_stroke(cr);
  cairo_set_line_width(cr, width);
  set(cr, c);
  line(cr, a, b);
  cairo_stroke(cr);
  // Unit normal of the bone on screen, turned toward the light.
  double nx = -(b.y - a.y), ny = b.x - a.x;
  const double n = std::hypot(nx, ny);
  if (n < 1e-9) nx = -0.6, ny = -0.8;
  else nx /= n, ny /= n;
  if (nx * -0.6 + ny * -0.8 < 0) nx = -nx, ny = -ny;
  const double off = 0.2 * width;
  cairo_set_line_width(cr, 0.3 * width);
  set(cr, mix(c, {1, 1, 1}, 0.55), 0.8);
  cairo_move_to(cr, a.x + nx * off, a.y + ny * off);
  cairo_line_to(cr, b.x + nx * off, b.y + ny * off);
  cairo_stroke(cr);
}

void draw_disc(cairo_t* cr, const View::Screen& p, double radius, const Rgb& c) {
  cairo_arc(cr, p.x, p.y, radius, 0, 2 * M_PI);
  set(cr, mix(c, {0, 0, 0}, 0.35));
  cairo_fill(cr);
}

void draw_head(cairo_t* cr, const View::Screen& centre, double radius, const View::Screen& nose, const Rgb& c) {
  cairo_arc(cr, centre.x, centre.y, radius + 0.75, 0, 2 * M_PI);
  set(cr, mix(c, {0, 0, 0}, 0.45));
  cairo_fill(cr);
  cairo_pattern_t* shade =
      cairo_pattern_create_radial(centre.x - 0.35 * radius, centre.y - 0.35 * radius, 0.1 * radius, centre.x, centre.y, radius);
  const Rgb hi = mix(c, {1, 1, 1}, 0.45);
  cairo_pattern_add_color_stop_rgb(shade, 0, hi.r, hi.g, hi.b);
  cairo_pattern_add_color_stop_rgb(shade, 1, c.r, c.g, c.b);
  cairo_arc(cr, centre.x, centre.y, radius, 0, 2 * M_PI);
  cairo_set_source(cr, shade);
  cairo_fill(cr);
  cairo_pattern_destroy(shade);
  // Which way the face points: a nose from the centre, long when seen from the side.
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  cairo_set_line_width(cr, std::max(1.5, 0.28 * radius));
  set(cr, mix(c, {0, 0, 0}, 0.55));
  line(cr, centre, nose);
  cairo_stroke(cr);
}

void draw_figure(cairo_t* cr, const Figure& f, const FigureStyle& st, const View& v, int64_t t) {
  const Vec3* pose = f.frame(t);
  draw_shadow(cr, f, st, v, pose);

  struct Item {
    double depth;
    int point;  // the bone ending at this point; the head item uses f.head_top or -1
    bool head;
  };
  std::vector<Item> items;  // (bones + head) far to near
  std::vector<View::Screen> s(f.num_points());  // (points) screen positions
  for (int i = 0; i < f.num_points(); ++i) s[i] = v.project(pose[i]);
  for (int i = 1; i < f.num_points(); ++i)
    if (st.bone_width[i] > 0) items.push_back({(s[i].depth + s[f.parents[i]].depth) / 2, i, false});
  // The head's centre: half way up from the Head joint to the top of the head (or along up).
  Vec3 head_centre = Vec3::Zero();
  if (f.head >= 0) {
    const Vec3 h = pose[f.head];
    const Vec3 dir = f.head_top >= 0 ? Vec3((pose[f.head_top] - h).normalized()) : f.up;
    head_centre = h + 0.9 * st.head_radius * dir;
    items.push_back({v.project(head_centre).depth, f.head, true});
  }
  std::stable_sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.depth < b.depth; });
  const double z0 = items.empty() ? 0 : items.front().depth, z1 = items.empty() ? 1 : items.back().depth;
  auto fade = [&](const Rgb& c, double depth) {
    const double near = z1 - z0 > 1e-9 ? (depth - z0) / (z1 - z0) : 1;
    return mix(c, kPanel, 0.42 * (1 - near));
  };
  if (st.joint_disc[0] && f.num_points() > 0) draw_disc(cr, s[0], 0.55 * 0.04 * st.height * v.scale, fade(kCentre, s[0].depth));
  for (const Item& it : items) {
    if (it.head) {
      const View::Screen c = v.project(head_centre);
      const View::Screen nose = v.project(head_centre + 1.35 * st.head_radius * f.facing[t]);
      draw_head(cr, c, st.head_radius * v.scale, nose, fade(colour_of(BodySide::Centre), it.depth));
      continue;
    }
    const int i = it.point, p = f.parents[i];
    const Rgb c = fade(colour_of(f.sides[i]), it.depth);
    const double w = st.bone_width[i] * v.scale;
    draw_bone(cr, s[p], s[i], w, c);
    if (st.joint_disc[i]) draw_disc(cr, s[i], std::max(1.5, 0.62 * w), c);
  }
}

std::string fmt(const char* format, double a, double b = 0, double c = 0) {
  char buf[128];
  std::snprintf(buf, sizeof buf, format, a, b, c);
  return buf;
}

}  // namespace

std::array<uint8_t, 3> canvas_colour() { return bytes(kCanvas); }
std::array<uint8_t, 3> panel_colour() { return bytes(kPanel); }
std::array<uint8_t, 3> side_colour(BodySide side) { return bytes(colour_of(side)); }

SceneLayout layout_scene(const std::vector<const Figure*>& figures, const std::vector<ViewSide>& sides,
                         const Rect& region) {
  DG_CHECK(!figures.empty() && !sides.empty(), "layout_scene: nothing to show");
  SceneLayout L;
  L.region = region;
  const double unit = std::min(region.w, region.h);
  const double head_h = std::max(18.0, 0.075 * region.h), foot_h = std::max(16.0, 0.06 * region.h);
  const double pad = std::max(3.0, 0.012 * unit);
  L.header = {region.x, region.y, region.w, head_h};
  L.footer = {region.x, region.y + region.h - foot_h, region.w, foot_h};
  const Rect body{region.x + pad, region.y + head_h, region.w - 2 * pad, region.h - head_h - foot_h};
  const int n = static_cast<int>(figures.size()), nv = static_cast<int>(sides.size());
  // One figure: its views side by side. Several: a column per figure, its views stacked.
  const int cols = n == 1 ? nv : n, rows = n == 1 ? 1 : nv;
  const double pw = (body.w - (cols - 1) * pad) / cols, ph = (body.h - (rows - 1) * pad) / rows;
  DG_CHECK(pw >= 8 && ph >= 8, "the image is too small for ", n, " figure(s) with ", nv, " view(s)");
  auto panel = [&](int fi, int vi) {
    const int c = n == 1 ? vi : fi, r = n == 1 ? 0 : vi;
    return Rect{body.x + c * (pw + pad), body.y + r * (ph + pad), pw, ph};
  };
  // The figure sits below the view's name, in the panel less a top band.
  auto fit_rect = [&](const Rect& p) {
    const double band = std::max(12.0, 0.07 * p.h);
    return Rect{p.x, p.y + band, p.w, p.h - band};
  };
  double scale = std::numeric_limits<double>::infinity();
  for (int fi = 0; fi < n; ++fi) {
    DG_CHECK(figures[fi]->frames > 0, figures[fi]->label, ": no frames to show");
    L.styles.push_back(style_of(*figures[fi]));
    L.views.emplace_back();
    for (int vi = 0; vi < nv; ++vi) {
      L.views[fi].push_back(orient_view(*figures[fi], sides[vi]));
      const Rect r = fit_rect(panel(fi, vi));
      scale = std::min(scale, fit_scale(*figures[fi], L.views[fi][vi], r, 0.06 * std::min(r.w, r.h)));
    }
  }
  for (int fi = 0; fi < n; ++fi)
    for (int vi = 0; vi < nv; ++vi) {
      place_view(*figures[fi], L.views[fi][vi], fit_rect(panel(fi, vi)), scale);
      L.views[fi][vi].panel = panel(fi, vi);
      // place_view centred the figure in the fit rectangle; keep that centre in the full panel.
      const Rect r = fit_rect(panel(fi, vi));
      L.views[fi][vi].cy += (r.y + r.h / 2 - (L.views[fi][vi].panel.y + L.views[fi][vi].panel.h / 2)) / scale;
    }
  return L;
}

int64_t frame_at(const Figure& f, double seconds) {
  const int64_t k = static_cast<int64_t>(std::llround(seconds * f.fps));
  return std::clamp<int64_t>(k, 0, f.frames - 1);
}

void draw_scene_background(Canvas& canvas, const SceneLayout& L, const std::vector<const Figure*>& figures) {
  DG_CHECK(figures.size() == L.views.size(), "draw_scene: ", figures.size(), " figures for a layout of ", L.views.size());
  cairo_t* cr = canvas.cairo();
  cairo_save(cr);
  cairo_rectangle(cr, L.region.x, L.region.y, L.region.w, L.region.h);
  cairo_clip(cr);
  set(cr, kCanvas);
  cairo_paint(cr);
  const double small = 0.42 * L.footer.h;
  for (size_t fi = 0; fi < figures.size(); ++fi)
    for (const View& v : L.views[fi]) {
      cairo_save(cr);
      rounded_rect(cr, v.panel, std::min(8.0, 0.03 * std::min(v.panel.w, v.panel.h)));
      set(cr, kPanel);
      cairo_fill_preserve(cr);
      cairo_clip(cr);
      draw_floor(cr, *figures[fi], L.styles[fi], v);
      cairo_restore(cr);
      text(cr, view_name(v.side), v.panel.x + 0.6 * small, v.panel.y + 1.5 * small, small, false, kSubtleText);
    }
  // Legend: which colour is which side.
  const double baseline = L.footer.y + 0.68 * L.footer.h;
  const double r = 0.3 * small, right = L.footer.x + L.footer.w - 0.6 * small;
  text(cr, "right", right, baseline, small, false, kText, 1);
  cairo_text_extents_t e;
  cairo_text_extents(cr, "right", &e);
  double x = right - e.x_advance - 1.6 * r;
  cairo_arc(cr, x, baseline - 0.35 * small, r, 0, 2 * M_PI);
  set(cr, kRight);
  cairo_fill(cr);
  text(cr, "left", x - 4 * r, baseline, small, false, kText, 1);
  cairo_text_extents(cr, "left", &e);
  x = x - 4 * r - e.x_advance - 1.6 * r;
  cairo_arc(cr, x, baseline - 0.35 * small, r, 0, 2 * M_PI);
  set(cr, kLeft);
  cairo_fill(cr);
  cairo_restore(cr);
}

void draw_scene_moment(Canvas& canvas, const SceneLayout& L, const std::vector<const Figure*>& figures, double seconds) {
  DG_CHECK(figures.size() == L.views.size(), "draw_scene: ", figures.size(), " figures for a layout of ", L.views.size());
  cairo_t* cr = canvas.cairo();
  cairo_save(cr);
  const int n = static_cast<int>(figures.size());
  const double title = 0.5 * L.header.h, small = 0.42 * L.footer.h;
  for (int fi = 0; fi < n; ++fi) {
    const Figure& f = *figures[fi];
    const int64_t t = frame_at(f, seconds);
    for (const View& v : L.views[fi]) {
      cairo_save(cr);
      cairo_rectangle(cr, v.panel.x, v.panel.y, v.panel.w, v.panel.h);
      cairo_clip(cr);
      draw_figure(cr, f, L.styles[fi], v, t);
      cairo_restore(cr);
    }
    // The label above the figure's column (one figure: at the left of the title bar).
    const Rect& p0 = L.views[fi][0].panel;
    const double cx = n == 1 ? L.header.x + 0.6 * small : p0.x + p0.w / 2;
    std::string label = f.label;
    if (t == f.frames - 1 && seconds * f.fps > f.frames - 0.5) label += " (ended)";
    text(cr, label, cx, L.header.y + 0.68 * L.header.h, title, true, kText, n == 1 ? 0 : 0.5);
  }
  const Figure& first = *figures[0];
  const int64_t t0 = frame_at(first, seconds);
  text(cr,
       fmt("frame %.0f / %.0f", double(t0), double(first.frames)) +
           fmt("    %.2f s / %.2f s", seconds, first.seconds()) + fmt("    %g fps", std::round(first.fps * 100) / 100),
       L.footer.x + 0.6 * small, L.footer.y + 0.68 * L.footer.h, small, false, kText);
  cairo_restore(cr);
}

void draw_scene(Canvas& canvas, const SceneLayout& L, const std::vector<const Figure*>& figures, double seconds) {
  draw_scene_background(canvas, L, figures);
  draw_scene_moment(canvas, L, figures, seconds);
}

DG_NAMESPACE_END
