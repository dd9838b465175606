#pragma once
// A byte record of plain values, written in order and read back in the same order: the snapshot
// of an environment mid-episode inside a checkpoint. Values are stored in the machine's own
// representation (a checkpoint is read on the kind of machine that wrote it).

#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "cdm/core/error.h"
#include "cdm/core/random.h"

namespace cdm {

// Appends values to a byte vector.
class ByteWriter {
 public:
  template <class T>
  void put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>, "ByteWriter::put takes plain values");
    put_raw(&value, sizeof value);
  }
  void put_raw(const void* data, size_t size) {
    const auto* p = static_cast<const uint8_t*>(data);
    bytes_.insert(bytes_.end(), p, p + size);
  }
  void put(const Rng& rng) {
    const auto st = rng.state();
    put(st.s);
    put(static_cast<uint8_t>(st.has_spare));
    put(st.spare);
  }
  const std::vector<uint8_t>& bytes() const { return bytes_; }

 private:
  std::vector<uint8_t> bytes_;
};

// Reads what a ByteWriter wrote; running past the end, or leaving bytes unread at finish(), throws
// cdm::Error naming `what`.
class ByteReader {
 public:
  ByteReader(const uint8_t* data, size_t size, std::string what) : data_(data), size_(size), what_(std::move(what)) {}
  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>, "ByteReader::get returns plain values");
    T value;
    get_raw(&value, sizeof value);
    return value;
  }
  void get_raw(void* out, size_t size) {
    if (size > size_ - pos_) {
      throw Error(what_ + ": the record ends early (" + std::to_string(size_) + " bytes)");
    }
    std::memcpy(out, data_ + pos_, size);
    pos_ += size;
  }
  void get(Rng& rng) {
    Rng::State st;
    st.s = get<decltype(st.s)>();
    st.has_spare = get<uint8_t>() != 0;
    st.spare = get<double>();
    rng.set_state(st);
  }
  // Throws when bytes are left over (the record was written by something else).
  void finish() const {
    if (pos_ != size_) {
      throw Error(what_ + ": " + std::to_string(size_ - pos_) + " bytes are left over after " +
                  std::to_string(pos_));
    }
  }
  const std::string& what() const { return what_; }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
  std::string what_;
};

}  // namespace cdm
