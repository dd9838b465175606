#pragma once
// An advisory lock (flock) on a file, held by this process until the FileLock is destroyed. The
// kernel drops it when the process exits or is killed, so the lock of a dead process never blocks.

#include <string>

#include "cdm/core/error.h"

namespace cdm {

// Thrown when another process holds the lock; holder() is its PID (0 if it could not be read).
class LockedError : public Error {
 public:
  LockedError(const std::string& what, long holder) : Error(what), holder_(holder) {}
  long holder() const { return holder_; }

 private:
  long holder_;
};

class FileLock {
 public:
  // Takes the lock on `path` (created when missing) without waiting and writes this process's PID
  // into the file; throws LockedError naming the holder when another process (or another FileLock
  // of this one) holds it, Error when the file cannot be opened.
  explicit FileLock(const std::string& path);
  ~FileLock();
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
};

}  // namespace cdm
