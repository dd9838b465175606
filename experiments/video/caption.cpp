#include "experiments/video/caption.h"

#include <algorithm>

#include "experiments/video/cairo_frame.h"

namespace cdm::experiments::video {

void draw_caption(Frame& frame, const std::string& text) {
  CairoFrame surface(frame.width, frame.height);
  surface.load(frame);
  cairo_t* cr = surface.cr();
  const double size = std::max(8.0, frame.height / 28.0);
  cairo_select_font_face(cr, "monospace", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
  cairo_text_extents_t ext;
  cairo_text_extents(cr, text.c_str(), &ext);
  const double pad = size * 0.4;
  cairo_set_source_rgba(cr, 0.0, 0.0, 0.0, 0.6);
  cairo_rectangle(cr, 0, 0, ext.x_advance + 2 * pad, size * 1.25 + 2 * pad);
  cairo_fill(cr);
  cairo_set_source_rgb(cr, 1.0, 1.0, 1.0);
  cairo_move_to(cr, pad, pad + size);
  cairo_show_text(cr, text.c_str());
  surface.store(frame);
}

}  // namespace cdm::experiments::video
