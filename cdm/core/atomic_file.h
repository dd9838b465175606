#pragma once
// Atomic file writes: every file the program writes goes through a temporary file beside the
// target, flushed to disk, then renamed over it, so a reader (or a process killed at any moment)
// sees the old file or the new one, never a part.

#include <functional>
#include <string>

#include <torch/serialize/archive.h>

namespace cdm {

// Calls `write(tmp)` to produce the new content at the temporary path `tmp` (= path + ".tmp"),
// fsyncs it, renames it to `path` and fsyncs the directory. A failed write (an exception from
// `write`, or a failing sync or rename) removes the temporary file, leaves `path` as it was and
// throws cdm::Error naming the file.
void write_file_atomic(const std::string& path, const std::function<void(const std::string& tmp)>& write);

// write_file_atomic() of a text (or any bytes); a failed write (a full disk) throws cdm::Error naming
// the file and the system's reason.
void write_text_atomic(const std::string& path, const std::string& text);

// The bytes of a LibTorch archive, serialized in memory.
std::string archive_bytes(torch::serialize::OutputArchive& archive);

// write_file_atomic() of a LibTorch archive (checkpoints, saved buffers).
void write_archive_atomic(const std::string& path, torch::serialize::OutputArchive& archive);

}  // namespace cdm
