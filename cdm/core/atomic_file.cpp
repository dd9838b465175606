#include "cdm/core/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>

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
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) throw Error(fmt::format("cannot write '{}': {}", tmp, std::strerror(errno)));
    const char* p = text.data();
    size_t left = text.size();
    while (left > 0) {
      const ssize_t n = ::write(fd, p, left);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        const std::string why = n < 0 ? std::strerror(errno) : std::string("nothing written");
        ::close(fd);
        throw Error(fmt::format("cannot write '{}': {}", tmp, why));
      }
      p += n;
      left -= static_cast<size_t>(n);
    }
    if (::close(fd) != 0) throw Error(fmt::format("cannot write '{}': {}", tmp, std::strerror(errno)));
  });
}

std::string archive_bytes(torch::serialize::OutputArchive& archive) {
  // In memory first: LibTorch's file writer finishes the zip in its destructor, where a full disk
  // would end the program instead of raising an error.
  std::ostringstream out(std::ios::binary);
  try {
    archive.save_to(out);
  } catch (const c10::Error& e) {
    throw Error(fmt::format("cannot serialize: {}", e.what_without_backtrace()));
  }
  return std::move(out).str();
}

void write_archive_atomic(const std::string& path, torch::serialize::OutputArchive& archive) {
  write_text_atomic(path, archive_bytes(archive));
}

}  // namespace cdm
