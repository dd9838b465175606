#pragma once
// Reading MP4 files back with Debian's ffprobe and ffmpeg, independently of the writer.

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace cdm::test {

// The standard output of a shell command.
inline std::string command_output(const std::string& cmd) {
  std::string out;
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(::popen(cmd.c_str(), "r"), ::pclose);
  if (!pipe) return out;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe.get())) > 0) out.append(buf.data(), n);
  return out;
}

struct VideoFacts {
  std::string codec;
  int width = 0, height = 0, frames = 0;
};

// ffprobe's codec, size and decoded frame count of the first video stream.
inline VideoFacts probe_video(const std::string& path) {
  const auto out = command_output("ffprobe -v error -select_streams v:0 -count_frames -show_entries "
                                  "stream=codec_name,width,height,nb_read_frames -of csv=p=0 '" + path + "'");
  VideoFacts f;
  char codec[64] = "";
  if (std::sscanf(out.c_str(), "%63[^,],%d,%d,%d", codec, &f.width, &f.height, &f.frames) == 4) f.codec = codec;
  return f;
}

// Frame `index` of a video decoded by ffmpeg to RGB bytes.
inline std::vector<uint8_t> decoded_frame(const std::string& path, int index) {
  const auto out = command_output("ffmpeg -v error -i '" + path + "' -vf 'select=eq(n\\," + std::to_string(index) +
                                  ")' -frames:v 1 -f rawvideo -pix_fmt rgb24 -");
  return std::vector<uint8_t>(out.begin(), out.end());
}

// Standard deviation of the bytes: 0 for a blank picture.
inline double pixel_std(const std::vector<uint8_t>& px) {
  if (px.empty()) return 0.0;
  double sum = 0, sq = 0;
  for (auto v : px) sum += v;
  const double mean = sum / px.size();
  for (auto v : px) sq += (v - mean) * (v - mean);
  return std::sqrt(sq / px.size());
}

}  // namespace cdm::test
