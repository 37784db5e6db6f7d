// An RGB image to draw on: a Cairo image surface, kept out of the headers so that only the render
// library compiles against Cairo.
#pragma once
#include <array>
#include <cstdint>
#include <string>

#include "tensor/real.hpp"

struct _cairo;
struct _cairo_surface;

DG_NAMESPACE_BEGIN

class Canvas {
 public:
  Canvas(int width, int height);  // even sizes suit H.264; any size >= 16 works here
  ~Canvas();
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;

  int width() const { return width_; }
  int height() const { return height_; }
  // (height, stride) bytes, 4 per pixel in memory order B, G, R, A (Cairo's ARGB32 on a
  // little-endian machine), opaque.
  const uint8_t* pixels() const;
  int stride() const;
  void fill(const std::array<uint8_t, 3>& rgb);    // the whole image in one colour
  void copy_from(const Canvas& other);             // same size: its pixels become ours
  std::array<uint8_t, 3> rgb(int x, int y) const;  // one pixel, for tests; (x, y) inside the image
  void write_png(const std::string& path) const;    // atomically

  _cairo* cairo() { return cr_; }

 private:
  int width_, height_;
  _cairo_surface* surface_;
  _cairo* cr_;
};

DG_NAMESPACE_END
