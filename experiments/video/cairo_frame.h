#pragma once
// A Cairo image surface of a frame's size and its conversion to the frame's RGB bytes: what the
// classic scenes draw on and what the caption is drawn with.

#include <cairo.h>

#include "experiments/video/frame.h"

namespace cdm::experiments::video {

class CairoFrame {
 public:
  CairoFrame(int width, int height);
  ~CairoFrame();
  CairoFrame(const CairoFrame&) = delete;
  CairoFrame& operator=(const CairoFrame&) = delete;

  cairo_t* cr() { return cr_; }
  // Copies `frame`'s pixels onto the surface (same size).
  void load(const Frame& frame);
  // Writes the surface's pixels into `frame` (same size).
  void store(Frame& frame);

 private:
  cairo_surface_t* surface_;
  cairo_t* cr_;
};

}  // namespace cdm::experiments::video
