#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "experiments/video/scene.h"
#include "experiments/video/video_writer.h"
#include "tests/experiments/video/probe.h"
#include "tests/support/temp_dir.h"

using namespace cdm;
using experiments::video::Frame;
using experiments::video::RenderError;
using experiments::video::VideoWriter;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace {

Frame gradient(int w, int h, int shift) {
  Frame f(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const size_t i = (static_cast<size_t>(y) * w + x) * 3;
      f.rgb[i] = static_cast<uint8_t>(4 * x + shift);
      f.rgb[i + 1] = static_cast<uint8_t>(4 * y);
      f.rgb[i + 2] = 128;
    }
  }
  return f;
}

}  // namespace

TEST(VideoWriter, FfprobeReadsEveryFrameAtItsSizeAsH264) {
  cdm::test::TempDir tmp;
  const auto path = (tmp.path() / "clip.mp4").string();
  VideoWriter w(path, 64, 48, 10);
  for (int i = 0; i < 12; ++i) w.write(gradient(64, 48, 8 * i));
  EXPECT_FALSE(fs::exists(path));  // written beside it until closed
  w.close();
  const auto f = cdm::test::probe_video(path);
  EXPECT_EQ(f.codec, "h264");
  EXPECT_EQ(f.width, 64);
  EXPECT_EQ(f.height, 48);
  EXPECT_EQ(f.frames, 12);
  EXPECT_GT(cdm::test::pixel_std(cdm::test::decoded_frame(path, 5)), 10.0);
  int files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(tmp.path())) ++files;
  EXPECT_EQ(files, 1);  // no partial file or log left
}

TEST(VideoWriter, AVideoNeverClosedLeavesNoFile) {
  cdm::test::TempDir tmp;
  {
    VideoWriter w((tmp.path() / "cut.mp4").string(), 32, 32, 10);
    w.write(gradient(32, 32, 0));
  }
  EXPECT_TRUE(fs::is_empty(tmp.path()));
}

TEST(VideoWriter, AMissingDirectoryIsNamed) {
  cdm::test::TempDir tmp;
  try {
    VideoWriter w((tmp.path() / "no" / "a.mp4").string(), 32, 32, 10);
    FAIL() << "no error";
  } catch (const RenderError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no directory"));
  }
}

TEST(VideoWriter, AFrameOfAnotherSizeAndAMissingFfmpegAreNamed) {
  cdm::test::TempDir tmp;
  VideoWriter w((tmp.path() / "a.mp4").string(), 32, 32, 10);
  try {
    w.write(gradient(64, 32, 0));
    FAIL() << "no error";
  } catch (const RenderError& e) {
    EXPECT_THAT(e.what(), HasSubstr("a 64 x 32 frame for a 32 x 32 video"));
  }
  const std::string path = std::getenv("PATH");
  ::setenv("PATH", (tmp.path() / "nothing").c_str(), 1);
  try {
    VideoWriter none((tmp.path() / "b.mp4").string(), 32, 32, 10);
    ::setenv("PATH", path.c_str(), 1);
    FAIL() << "no error";
  } catch (const RenderError& e) {
    ::setenv("PATH", path.c_str(), 1);
    EXPECT_THAT(e.what(), HasSubstr("ffmpeg, which is not on PATH"));
  }
}

TEST(VideoWriter, FfmpegsOwnFailureIsReportedWithItsMessage) {
  cdm::test::TempDir tmp;
  // ffmpeg cannot open its output: a directory stands where it writes.
  fs::create_directories(tmp.path() / "v.mp4.partial.mp4");
  VideoWriter w((tmp.path() / "v.mp4").string(), 32, 32, 10);
  try {
    for (int i = 0; i < 200; ++i) w.write(gradient(32, 32, i));
    w.close();
    FAIL() << "no error";
  } catch (const RenderError& e) {
    EXPECT_THAT(e.what(), HasSubstr("ffmpeg could not write"));
  }
}
