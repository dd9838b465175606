#pragma once
// Files that carry a CRC-32 of their content (checkpoints): an 8-byte magic, the payload's length
// and its CRC-32 (8 bytes each, little-endian), then the payload. A damaged or truncated file is
// refused with a message naming it instead of being parsed.

#include <string>

namespace cdm {

// The framed bytes of `payload` under `magic` (exactly 8 characters).
std::string checksummed(const std::string& payload, const std::string& magic);

// What read_checksummed() found.
struct ChecksummedContent {
  std::string payload;       // the content (the whole file when it has no frame)
  bool framed = false;       // false: the file does not start with `magic` (an older, unframed file)
};

// Reads `path`; a framed file whose length or CRC-32 does not match its payload throws InputError
// naming the file; a missing or unreadable file throws InputError.
ChecksummedContent read_checksummed(const std::string& path, const std::string& magic);

}  // namespace cdm
