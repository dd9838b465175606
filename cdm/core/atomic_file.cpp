#include "cdm/core/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>

#include "cdm/core/error.h"

namespace cdm {
namespace {

namespace fs = std::filesystem;

// fsync of a file or a directory; false on failure (errno set).
bool sync_path(const std::string& path, bool directory) {
  const int fd = ::open(path.c_str(), directory ? O_RDONLY | O_DIRECTORY : O_RDONLY);
  if (fd < 0) return false;
  const bool ok = ::fsync(fd) == 0;
  ::close(fd);
  return ok;
}

}  // namespace

void write_file_atomic(const std::string& path, const std::function<void(const std::string& tmp)>& write) {
  const std::string tmp = path + ".tmp";
  auto discard = [&tmp] {
    std::error_code ec;
    fs::remove(tmp, ec);
  };
  try {
    write(tmp);
  } catch (const Error&) {
    discard();
    throw;
  } catch (const std::exception& e) {
    discard();
    throw Error(fmt::format("cannot write '{}': {}", tmp, e.what()));
  }
  if (!sync_path(tmp, false)) {
    const std::string why = std::strerror(errno);
    discard();
    throw Error(fmt::format("cannot write '{}': {}", tmp, why));
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    discard();
    throw Error(fmt::format("cannot move '{}' to '{}': {}", tmp, path, ec.message()));
  }
  const fs::path parent = fs::path(path).parent_path();
  sync_path(parent.empty() ? std::string(".") : parent.string(), true);  // best effort: the rename is done
}

void write_text_atomic(const std::string& path, const std::string& text) {
  write_file_atomic(path, [&text](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::trunc | std::ios::binary);
    if (!out) throw Error(fmt::format("cannot write '{}'", tmp));
    out << text;
    out.flush();
    if (!out) throw Error(fmt::format("cannot write '{}': write failed", tmp));
  });
}

void write_archive_atomic(const std::string& path, torch::serialize::OutputArchive& archive) {
  write_file_atomic(path, [&archive](const std::string& tmp) {
    try {
      archive.save_to(tmp);
    } catch (const c10::Error& e) {
      throw Error(fmt::format("cannot write '{}': {}", tmp, e.what_without_backtrace()));
    }
  });
}

}  // namespace cdm
