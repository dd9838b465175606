#include "experiments/video/cairo_frame.h"

#include <cstdint>
#include <cstring>

#include <fmt/format.h>

#include "experiments/video/scene.h"

namespace cdm::experiments::video {

CairoFrame::CairoFrame(int width, int height)
    : surface_(cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height)), cr_(cairo_create(surface_)) {
  if (cairo_surface_status(surface_) != CAIRO_STATUS_SUCCESS || cairo_status(cr_) != CAIRO_STATUS_SUCCESS) {
    const auto message = cairo_status_to_string(cairo_surface_status(surface_));
    cairo_destroy(cr_);
    cairo_surface_destroy(surface_);
    throw RenderError(fmt::format("Cairo cannot make a {} x {} image: {}", width, height, message));
  }
}

CairoFrame::~CairoFrame() {
  cairo_destroy(cr_);
  cairo_surface_destroy(surface_);
}

// CAIRO_FORMAT_RGB24 keeps a pixel in a native-endian 32-bit word, 0x00RRGGBB.
void CairoFrame::load(const Frame& frame) {
  cairo_surface_flush(surface_);
  unsigned char* data = cairo_image_surface_get_data(surface_);
  const int stride = cairo_image_surface_get_stride(surface_);
  for (int y = 0; y < frame.height; ++y) {
    auto* row = reinterpret_cast<uint32_t*>(data + static_cast<ptrdiff_t>(y) * stride);
    const uint8_t* src = frame.rgb.data() + static_cast<size_t>(y) * frame.width * 3;
    for (int x = 0; x < frame.width; ++x, src += 3) {
      row[x] = (uint32_t{src[0]} << 16) | (uint32_t{src[1]} << 8) | uint32_t{src[2]};
    }
  }
  cairo_surface_mark_dirty(surface_);
}

void CairoFrame::store(Frame& frame) {
  cairo_surface_flush(surface_);
  const unsigned char* data = cairo_image_surface_get_data(surface_);
  const int stride = cairo_image_surface_get_stride(surface_);
  for (int y = 0; y < frame.height; ++y) {
    const auto* row = reinterpret_cast<const uint32_t*>(data + static_cast<ptrdiff_t>(y) * stride);
    uint8_t* dst = frame.rgb.data() + static_cast<size_t>(y) * frame.width * 3;
    for (int x = 0; x < frame.width; ++x, dst += 3) {
      dst[0] = static_cast<uint8_t>(row[x] >> 16);
      dst[1] = static_cast<uint8_t>(row[x] >> 8);
      dst[2] = static_cast<uint8_t>(row[x]);
    }
  }
}

}  // namespace cdm::experiments::video
