#pragma once
// Text drawn into a frame's top-left corner (the episode's return and step), with Cairo.

#include <string>

#include "experiments/video/frame.h"

namespace cdm::experiments::video {

// Draws `text` in white on a dark band in the top-left corner of `frame`.
void draw_caption(Frame& frame, const std::string& text);

}  // namespace cdm::experiments::video
