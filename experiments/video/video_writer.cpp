#include "experiments/video/video_writer.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include <fmt/format.h>

#include "experiments/video/scene.h"

extern char** environ;

namespace fs = std::filesystem;

namespace cdm::experiments::video {
namespace {

std::string find_on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/bin:/bin");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    const auto candidate = fs::path(dir.empty() ? "." : dir) / program;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate.string();
  }
  return "";
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string s = ss.str();
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

}  // namespace

bool have_ffmpeg() { return !find_on_path("ffmpeg").empty(); }

VideoWriter::VideoWriter(std::string path, int width, int height, double fps)
    : path_(std::move(path)), width_(width), height_(height) {
  const std::string ffmpeg = find_on_path("ffmpeg");
  if (ffmpeg.empty()) {
    throw RenderError("videos are encoded by ffmpeg, which is not on PATH (on Debian: apt-get install ffmpeg; "
                      "cmake/setup.sh installs it)");
  }
  const auto parent = fs::absolute(path_).parent_path();
  if (!fs::is_directory(parent)) throw RenderError(fmt::format("cannot write video {}: no directory {}", path_, parent.string()));
  partial_ = path_ + ".partial.mp4";
  log_ = path_ + ".ffmpeg.log";
  // A socket rather than a pipe: send() with MSG_NOSIGNAL reports an ffmpeg that died as an error
  // instead of raising SIGPIPE in this process.
  int fds[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, fds) != 0) {
    throw RenderError(fmt::format("cannot start ffmpeg: socketpair: {}", std::strerror(errno)));
  }
  const std::vector<std::string> args{ffmpeg, "-hide_banner", "-loglevel", "error", "-nostdin", "-y",
                                      "-f", "rawvideo", "-pix_fmt", "rgb24",
                                      "-s", fmt::format("{}x{}", width, height), "-r", fmt::format("{}", fps),
                                      "-i", "pipe:0", "-an", "-c:v", "libx264", "-preset", "veryfast",
                                      "-pix_fmt", "yuv420p", "-movflags", "+faststart", "-f", "mp4", partial_};
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[1], 0);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  // -nostdin keeps ffmpeg from reading commands from stdin; the frames come as the input file.
  const int rc = posix_spawn(&pid_, ffmpeg.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(fds[1]);
  if (rc != 0) {
    ::close(fds[0]);
    pid_ = -1;
    throw RenderError(fmt::format("cannot start {}: {}", ffmpeg, std::strerror(rc)));
  }
  fd_ = fds[0];
}

VideoWriter::~VideoWriter() {
  if (fd_ >= 0) ::close(fd_);
  if (pid_ > 0) {
    ::kill(pid_, SIGKILL);
    int status = 0;
    ::waitpid(pid_, &status, 0);
  }
  std::error_code ec;
  fs::remove(partial_, ec);
  fs::remove(log_, ec);
}

void VideoWriter::fail(const std::string& what) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  int status = 0;
  if (pid_ > 0) ::waitpid(pid_, &status, 0);
  pid_ = -1;
  const std::string message = read_text(log_);
  throw RenderError(fmt::format("ffmpeg could not write {}: {}{}", path_, what,
                                message.empty() ? "" : " (ffmpeg: " + message + ")"));
}

void VideoWriter::write(const Frame& frame) {
  if (frame.width != width_ || frame.height != height_) {
    throw RenderError(fmt::format("a {} x {} frame for a {} x {} video", frame.width, frame.height, width_, height_));
  }
  if (fd_ < 0) throw RenderError(fmt::format("video {} is closed", path_));
  const char* p = reinterpret_cast<const char*>(frame.rgb.data());
  size_t left = frame.rgb.size();
  while (left > 0) {
    const ssize_t n = ::send(fd_, p, left, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail(fmt::format("it stopped reading frames ({})", std::strerror(errno)));
    p += n;
    left -= static_cast<size_t>(n);
  }
  ++frames_;
}

void VideoWriter::close() {
  if (fd_ < 0) return;
  ::close(fd_);
  fd_ = -1;
  int status = 0;
  while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  pid_ = -1;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const std::string message = read_text(log_);
    throw RenderError(fmt::format("ffmpeg could not write {} (exit status {}){}", path_,
                                  WIFEXITED(status) ? WEXITSTATUS(status) : -1,
                                  message.empty() ? "" : ": " + message));
  }
  std::error_code ec;
  fs::rename(partial_, path_, ec);
  if (ec) throw RenderError(fmt::format("cannot move {} to {}: {}", partial_, path_, ec.message()));
  fs::remove(log_, ec);
}

}  // namespace cdm::experiments::video
