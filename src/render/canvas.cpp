#include "render/canvas.hpp"

#include <cairo.h>

#include <cstring>

#include "tensor/atomic_file.hpp"
#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

Canvas::Canvas(int width, int height) : width_(width), height_(height) {
  DG_CHECK(width >= 16 && height >= 16 && width <= 16384 && height <= 16384, "image size ", width, "x", height,
           " is outside 16..16384 pixels");
  surface_ = cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height);
  DG_CHECK(cairo_surface_status(surface_) == CAIRO_STATUS_SUCCESS, "cannot make a ", width, "x", height,
           " image: ", cairo_status_to_string(cairo_surface_status(surface_)));
  cr_ = cairo_create(surface_);
}

Canvas::~Canvas() {
  cairo_destroy(cr_);
  cairo_surface_destroy(surface_);
}

const uint8_t* Canvas::pixels() const {
  cairo_surface_flush(surface_);
  return cairo_image_surface_get_data(surface_);
}

int Canvas::stride() const { return cairo_image_surface_get_stride(surface_); }

void Canvas::fill(const std::array<uint8_t, 3>& rgb) {
  cairo_set_source_rgb(cr_, rgb[0] / 255.0, rgb[1] / 255.0, rgb[2] / 255.0);
  cairo_paint(cr_);
}

void Canvas::copy_from(const Canvas& other) {
  DG_CHECK(other.width_ == width_ && other.height_ == height_, "copying a ", other.width_, "x", other.height_,
           " image onto a ", width_, "x", height_, " one");
  cairo_surface_flush(surface_);
  std::memcpy(cairo_image_surface_get_data(surface_), other.pixels(), static_cast<size_t>(stride()) * height_);
  cairo_surface_mark_dirty(surface_);
}

std::array<uint8_t, 3> Canvas::rgb(int x, int y) const {
  DG_CHECK(x >= 0 && y >= 0 && x < width_ && y < height_, "pixel (", x, ", ", y, ") is outside the ", width_, "x",
           height_, " image");
  const uint8_t* p = pixels() + static_cast<size_t>(y) * stride() + 4 * x;
  return {p[2], p[1], p[0]};
}

void Canvas::write_png(const std::string& path) const {
  cairo_surface_flush(surface_);
  write_atomically(path, [&](const std::string& tmp) {
    const cairo_status_t s = cairo_surface_write_to_png(surface_, tmp.c_str());
    DG_CHECK(s == CAIRO_STATUS_SUCCESS, "cannot write ", path, ": ", cairo_status_to_string(s));
  });
}

DG_NAMESPACE_END
