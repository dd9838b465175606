#pragma once
// An H.264 MP4 written by Debian's ffmpeg from raw RGB frames piped to it. The file appears under
// its name only when close() succeeds (it is written beside it and renamed).

#include <string>
#include <sys/types.h>

#include "experiments/video/frame.h"

namespace cdm::experiments::video {

class VideoWriter {
 public:
  // Starts ffmpeg for frames of width × height at `fps` frames per second; throws RenderError when
  // ffmpeg is not on PATH or does not start.
  VideoWriter(std::string path, int width, int height, double fps);
  // Without close(): stops ffmpeg and leaves no file.
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  void write(const Frame& frame);
  // Ends the stream, waits for ffmpeg and renames the file into place; throws RenderError with
  // ffmpeg's message when it failed.
  void close();
  int frames() const { return frames_; }

 private:
  [[noreturn]] void fail(const std::string& what);

  std::string path_, partial_, log_;
  int width_, height_;
  int fd_ = -1;
  pid_t pid_ = -1;
  int frames_ = 0;
};

// Whether ffmpeg is on PATH.
bool have_ffmpeg();

}  // namespace cdm::experiments::video
