// `cdm render` and eval.video_every on tiny runs of every environment.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>

#include <sys/wait.h>

#include "experiments/run.h"
#include "tests/experiments/video/probe.h"
#include "tests/support/metrics_rows.h"
#include "tests/support/read_file.h"
#include "tests/support/run_cli.h"
#include "tests/support/temp_dir.h"
#include "tests/support/tiny_config.h"

using namespace cdm;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace {

// A 400-step SAC run of `env` with episodes of at most 30 steps.
fs::path tiny_run(const fs::path& root, const std::string& env, const std::vector<std::string>& extra = {}) {
  const auto dir = root / env;
  std::vector<std::string> args{"train", "--env", env, "--algo", "sac", "--steps", "400", "--seed", "1",
                                "--set", "schedule.warmup_steps=200", "--set", "schedule.iteration_steps=200",
                                "--set", "sac.hidden_width=16", "--set", "sac.batch_size=32", "--set",
                                "eval.episodes=1", "--set", "env.max_episode_steps=30", "--out", dir.string()};
  args.insert(args.end(), extra.begin(), extra.end());
  const auto r = test::run_cli(args);
  EXPECT_EQ(r.code, 0) << r.err;
  return dir;
}

}  // namespace

TEST(Render, EachEnvironmentIsFilmedOneFramePerStateAsH264) {
  test::TempDir tmp;
  for (const std::string env : {"pendulum", "cartpole_continuous", "reacher", "half_cheetah", "walker2d"}) {
    SCOPED_TRACE(env);
    const auto dir = tiny_run(tmp.path(), env);
    const auto r = test::run_cli({"render", "--run", dir.string(), "--episodes", "2", "--width", "96", "--height",
                                  "64"});
    ASSERT_EQ(r.code, 0) << r.err;
    // "  DIR/videos/rl-video-episode-0.mp4: return -12.34, 30 steps, 31 frames"
    const std::regex line(R"((\S+rl-video-episode-(\d)\.mp4): return \S+, (\d+) steps, (\d+) frames)");
    int videos = 0;
    for (std::sregex_iterator it(r.out.begin(), r.out.end(), line), end; it != end; ++it, ++videos) {
      const std::string path = (*it)[1];
      const int steps = std::stoi((*it)[3]);
      EXPECT_EQ(path, (dir / "videos" / ("rl-video-episode-" + std::string((*it)[2]) + ".mp4")).string());
      EXPECT_GE(steps, 1);
      EXPECT_LE(steps, 30);
      const auto f = test::probe_video(path);
      EXPECT_EQ(f.codec, "h264");
      EXPECT_EQ(f.width, 96);
      EXPECT_EQ(f.height, 64);
      // The start state and the state after each step, as Gymnasium's RecordVideo films them.
      EXPECT_EQ(f.frames, steps + 1);
      EXPECT_EQ(std::stoi((*it)[4]), steps + 1);
      const auto px = test::decoded_frame(path, std::min(steps, 5));
      EXPECT_EQ(px.size(), 96u * 64u * 3u);
      EXPECT_GT(test::pixel_std(px), 10.0) << "a blank frame";
    }
    EXPECT_EQ(videos, 2) << r.out;
  }
}

TEST(Render, FilmingTrainingEvaluationsChangesNoMetricAndTheReportLinksTheVideos) {
  test::TempDir tmp;
  const auto plain = tiny_run(tmp.path() / "plain", "pendulum");
  const auto filmed = tiny_run(tmp.path() / "filmed", "pendulum", {"--set", "eval.video_every=1"});
  EXPECT_EQ(test::metrics_without_timings(plain / "metrics.csv"), test::metrics_without_timings(filmed / "metrics.csv"));
  EXPECT_TRUE(fs::exists(filmed / "videos" / "rl-video-step-200.mp4"));
  EXPECT_TRUE(fs::exists(filmed / "videos" / "rl-video-step-400.mp4"));
  EXPECT_EQ(test::probe_video((filmed / "videos" / "rl-video-step-400.mp4").string()).frames, 31);
  EXPECT_FALSE(fs::exists(plain / "videos"));
  const auto report = tmp.path() / "report";
  const auto r = test::run_cli({"report", "--runs", filmed.string(), "--out", report.string(), "--no-plots"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto md = test::read_file(report / "report.md");
  EXPECT_THAT(md, HasSubstr("- [rl-video-step-200.mp4](../filmed/pendulum/videos/rl-video-step-200.mp4)"));
  EXPECT_LT(md.find("rl-video-step-200.mp4"), md.find("rl-video-step-400.mp4"));
}

TEST(Render, ARunWithoutACheckpointOrAnOddSizeIsAClearError) {
  test::TempDir tmp;
  const auto none = test::run_cli({"render", "--run", (tmp.path() / "nothing").string()});
  EXPECT_EQ(none.code, 1);
  EXPECT_THAT(none.err, HasSubstr("is not a run directory"));
  const auto dir = tiny_run(tmp.path(), "pendulum");
  const auto odd = test::run_cli({"render", "--run", dir.string(), "--width", "99"});
  EXPECT_EQ(odd.code, 1);
  EXPECT_THAT(odd.err, HasSubstr("a video width of 99 pixels: give an even number"));
  EXPECT_FALSE(fs::exists(dir / "videos"));
}

TEST(Render, AMachineWithoutOffscreenOpenGLGetsAClearErrorAndNoVideo) {
  test::TempDir tmp;
  const auto dir = tiny_run(tmp.path(), "half_cheetah");
  // libglvnd finds no EGL driver when its vendor list names none: the state of a machine without one.
  const auto cdm = fs::path(CDM_BINARY_DIR) / "bin" / "cdm";
  const auto log = tmp.path() / "render.log";
  const int rc = std::system(("__EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent.json '" + cdm.string() + "' render --run '" +
                              dir.string() + "' > '" + log.string() + "' 2>&1")
                                 .c_str());
  ASSERT_TRUE(WIFEXITED(rc));
  EXPECT_EQ(WEXITSTATUS(rc), 1);
  EXPECT_THAT(test::read_file(log), HasSubstr("error: no offscreen OpenGL context for MuJoCo's renderer"));
  EXPECT_FALSE(fs::exists(dir / "videos"));
}
