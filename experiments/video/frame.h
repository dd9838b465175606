#pragma once
// One picture of an environment: rows top to bottom, 8-bit RGB.

#include <cstdint>
#include <vector>

namespace cdm::experiments::video {

struct Frame {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgb;  // width × height × 3 bytes

  Frame() = default;
  Frame(int w, int h) : width(w), height(h), rgb(static_cast<size_t>(w) * static_cast<size_t>(h) * 3) {}
};

}  // namespace cdm::experiments::video
