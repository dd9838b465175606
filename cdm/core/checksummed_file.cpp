#include "cdm/core/checksummed_file.h"

#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <iterator>

#include <fmt/format.h>

#include "cdm/core/error.h"

namespace cdm {
namespace {

constexpr size_t kHeader = 24;  // magic, length, CRC

void put_u64(std::string& out, uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

uint64_t get_u64(const std::string& s, size_t at) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= uint64_t{static_cast<unsigned char>(s[at + i])} << (8 * i);
  return v;
}

uint64_t crc32_of(const char* data, size_t size) {
  uLong crc = ::crc32(0L, Z_NULL, 0);
  while (size > 0) {
    const auto chunk = static_cast<uInt>(std::min<size_t>(size, 1u << 30));
    crc = ::crc32(crc, reinterpret_cast<const Bytef*>(data), chunk);
    data += chunk;
    size -= chunk;
  }
  return crc;
}

}  // namespace

std::string checksummed(const std::string& payload, const std::string& magic) {
  if (magic.size() != 8) throw Error("checksummed: the magic must be 8 characters");
  std::string out;
  out.reserve(kHeader + payload.size());
  out += magic;
  put_u64(out, payload.size());
  put_u64(out, crc32_of(payload.data(), payload.size()));
  out += payload;
  return out;
}

ChecksummedContent read_checksummed(const std::string& path, const std::string& magic) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("'{}' cannot be opened", path));
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError(fmt::format("'{}' cannot be read", path));
  ChecksummedContent c;
  if (bytes.compare(0, magic.size(), magic) != 0) {
    c.payload = std::move(bytes);
    return c;
  }
  c.framed = true;
  if (bytes.size() < kHeader) throw InputError(fmt::format("'{}' is truncated: {} bytes", path, bytes.size()));
  const uint64_t length = get_u64(bytes, 8), crc = get_u64(bytes, 16);
  if (length != bytes.size() - kHeader) {
    throw InputError(fmt::format("'{}' is damaged or truncated: it holds {} bytes of content, its header says {}",
                                 path, bytes.size() - kHeader, length));
  }
  const uint64_t actual = crc32_of(bytes.data() + kHeader, length);
  if (actual != crc) {
    throw InputError(fmt::format("'{}' is damaged: the checksum of its content is {:08x}, its header says {:08x}",
                                 path, actual, crc));
  }
  c.payload = bytes.substr(kHeader);
  return c;
}

}  // namespace cdm
