#include "experiments/tensorboard.h"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstring>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "cdm/core/error.h"

namespace fs = std::filesystem;

namespace cdm::experiments {

namespace {

std::array<uint32_t, 256> crc32c_table() {
  std::array<uint32_t, 256> t{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? (c >> 1) ^ 0x82F63B78u : c >> 1;
    t[i] = c;
  }
  return t;
}

// Protocol-buffer wire format: varints, keys (field number << 3 | wire type), fixed-width values.
constexpr int kVarint = 0, kFixed64 = 1, kBytes = 2, kFixed32 = 5;

void put_varint(std::string& out, uint64_t v) {
  while (v >= 0x80) {
    out += static_cast<char>((v & 0x7F) | 0x80);
    v >>= 7;
  }
  out += static_cast<char>(v);
}
void put_key(std::string& out, int field, int wire) { put_varint(out, static_cast<uint64_t>(field) << 3 | wire); }
void put_bytes(std::string& out, int field, const std::string& bytes) {
  put_key(out, field, kBytes);
  put_varint(out, bytes.size());
  out += bytes;
}
template <class T>
void put_fixed(std::string& out, int field, T value) {
  static_assert(sizeof(T) == 4 || sizeof(T) == 8);
  put_key(out, field, sizeof(T) == 8 ? kFixed64 : kFixed32);
  char b[sizeof(T)];
  std::memcpy(b, &value, sizeof(T));  // little-endian on every platform this project builds for
  out.append(b, sizeof(T));
}

// A reader of one message's fields.
class Fields {
 public:
  explicit Fields(const std::string& bytes) : s_(bytes) {}
  bool next() {
    if (at_ == s_.size()) return false;
    const uint64_t key = varint();
    field_ = static_cast<int>(key >> 3);
    wire_ = static_cast<int>(key & 7);
    return true;
  }
  int field() const { return field_; }
  int wire() const { return wire_; }
  uint64_t varint() {
    uint64_t v = 0;
    for (int shift = 0; shift < 64; shift += 7) {
      need(1);
      const auto b = static_cast<uint8_t>(s_[at_++]);
      v |= static_cast<uint64_t>(b & 0x7F) << shift;
      if (!(b & 0x80)) return v;
    }
    throw InputError("TensorBoard event: a varint longer than 10 bytes");
  }
  std::string bytes() {
    const uint64_t n = varint();
    need(n);
    std::string b = s_.substr(at_, n);
    at_ += n;
    return b;
  }
  template <class T>
  T fixed() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, s_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return v;
  }
  void skip() {
    switch (wire_) {
      case kVarint: varint(); break;
      case kFixed64: fixed<uint64_t>(); break;
      case kBytes: bytes(); break;
      case kFixed32: fixed<uint32_t>(); break;
      default: throw InputError(fmt::format("TensorBoard event: unknown wire type {}", wire_));
    }
  }

 private:
  void need(uint64_t n) const {
    if (n > s_.size() - at_) throw InputError("TensorBoard event: a field runs past the end of its message");
  }
  const std::string& s_;
  size_t at_ = 0;
  int field_ = 0, wire_ = 0;
};

std::string text_value(const std::string& tag, const std::string& text) {
  std::string plugin, metadata, shape, tensor, value;
  put_bytes(plugin, 1, "text");     // PluginData.plugin_name
  put_bytes(metadata, 1, plugin);   // SummaryMetadata.plugin_data
  put_key(tensor, 1, kVarint);      // TensorProto.dtype
  put_varint(tensor, 7);            // DT_STRING
  put_bytes(tensor, 2, shape);      // tensor_shape: a scalar
  put_bytes(tensor, 8, text);       // string_val
  put_bytes(value, 1, tag);
  put_bytes(value, 9, metadata);
  put_bytes(value, 8, tensor);
  return value;
}

void decode_value(const std::string& bytes, TbEvent& e) {
  Fields f(bytes);
  std::string tag, text;
  float simple = 0.0f;
  bool has_simple = false, has_text = false;
  while (f.next()) {
    if (f.field() == 1 && f.wire() == kBytes) {
      tag = f.bytes();
    } else if (f.field() == 2 && f.wire() == kFixed32) {
      simple = f.fixed<float>();
      has_simple = true;
    } else if (f.field() == 8 && f.wire() == kBytes) {
      const auto tensor = f.bytes();
      Fields t(tensor);
      while (t.next()) {
        if (t.field() == 8 && t.wire() == kBytes) {
          text = t.bytes();
          has_text = true;
        } else {
          t.skip();
        }
      }
    } else {
      f.skip();
    }
  }
  if (has_simple) e.scalars.emplace_back(tag, simple);
  if (has_text) e.texts.emplace_back(tag, text);
}

uint64_t read_u64(const char* p) {
  uint64_t v;
  std::memcpy(&v, p, 8);
  return v;
}
uint32_t read_u32(const char* p) {
  uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}

std::string host_name() {
  char buf[256] = {};
  if (gethostname(buf, sizeof(buf) - 1) != 0 || buf[0] == '\0') return "localhost";
  return buf;
}

}  // namespace

uint32_t crc32c(const void* data, size_t size) {
  static const auto table = crc32c_table();
  const auto* p = static_cast<const uint8_t*>(data);
  uint32_t c = 0xFFFFFFFFu;
  for (size_t i = 0; i < size; ++i) c = table[(c ^ p[i]) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

uint32_t masked_crc32c(const void* data, size_t size) {
  const uint32_t c = crc32c(data, size);
  return ((c >> 15) | (c << 17)) + 0xA282EAD8u;
}

std::string encode_event(const TbEvent& e) {
  std::string out;
  put_fixed(out, 1, e.wall_time);
  put_key(out, 2, kVarint);
  put_varint(out, static_cast<uint64_t>(e.step));
  if (!e.file_version.empty()) put_bytes(out, 3, e.file_version);
  if (!e.scalars.empty() || !e.texts.empty()) {
    std::string summary;
    for (const auto& [tag, v] : e.scalars) {
      std::string value;
      put_bytes(value, 1, tag);
      put_fixed(value, 2, v);
      put_bytes(summary, 1, value);
    }
    for (const auto& [tag, text] : e.texts) put_bytes(summary, 1, text_value(tag, text));
    put_bytes(out, 5, summary);
  }
  return out;
}

TbEvent decode_event(const std::string& bytes) {
  TbEvent e;
  Fields f(bytes);
  while (f.next()) {
    if (f.field() == 1 && f.wire() == kFixed64) {
      e.wall_time = f.fixed<double>();
    } else if (f.field() == 2 && f.wire() == kVarint) {
      e.step = static_cast<int64_t>(f.varint());
    } else if (f.field() == 3 && f.wire() == kBytes) {
      e.file_version = f.bytes();
    } else if (f.field() == 5 && f.wire() == kBytes) {
      const auto summary = f.bytes();
      Fields s(summary);
      while (s.next()) {
        if (s.field() == 1 && s.wire() == kBytes) {
          decode_value(s.bytes(), e);
        } else {
          s.skip();
        }
      }
    } else {
      f.skip();
    }
  }
  return e;
}

std::string tfrecord(const std::string& data) {
  std::string out;
  const uint64_t n = data.size();
  char len[8];
  std::memcpy(len, &n, 8);
  const uint32_t len_crc = masked_crc32c(len, 8), data_crc = masked_crc32c(data.data(), data.size());
  out.append(len, 8);
  out.append(reinterpret_cast<const char*>(&len_crc), 4);
  out += data;
  out.append(reinterpret_cast<const char*>(&data_crc), 4);
  return out;
}

std::vector<std::string> read_tfrecords(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("cannot read '{}'", path.string()));
  const std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::string> records;
  size_t at = 0;
  while (s.size() - at >= 12) {
    const uint64_t n = read_u64(s.data() + at);
    if (read_u32(s.data() + at + 8) != masked_crc32c(s.data() + at, 8)) {
      throw InputError(fmt::format("'{}': the length of the record at byte {} fails its CRC", path.string(), at));
    }
    if (n > s.size() - at - 12 || s.size() - at - 12 - n < 4) break;  // cut off at the end
    const char* data = s.data() + at + 12;
    if (read_u32(data + n) != masked_crc32c(data, n)) {
      throw InputError(fmt::format("'{}': the record at byte {} fails its CRC", path.string(), at));
    }
    records.emplace_back(data, n);
    at += 12 + n + 4;
  }
  return records;
}

std::vector<TbEvent> read_event_dir(const fs::path& dir) {
  std::vector<fs::path> files;
  if (fs::is_directory(dir)) {
    for (const auto& entry : fs::directory_iterator(dir)) {
      if (entry.path().filename().string().find("tfevents") != std::string::npos) files.push_back(entry.path());
    }
  }
  std::sort(files.begin(), files.end());
  std::vector<TbEvent> events;
  for (const auto& f : files) {
    for (const auto& r : read_tfrecords(f)) events.push_back(decode_event(r));
  }
  return events;
}

std::string tensorboard_tag(const std::string& c) {
  const auto ends_with = [&](const std::string& suffix) {
    return c.size() > suffix.size() && c.compare(c.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  const auto starts_with = [&](const std::string& prefix) { return c.rfind(prefix, 0) == 0 && c.size() > prefix.size(); };
  if (starts_with("eval_")) return "eval/" + c.substr(5);
  if (c == "train_return" || c == "train_cost") return "train/" + c.substr(6);
  if (c == "iteration" || c == "env_steps") return "progress/" + c;
  if (c == "wall_s" || c == "plan_ms" || c == "model_transitions_per_s") return "time/" + c;
  if (ends_with("_loss")) return "loss/" + c.substr(0, c.size() - 5);
  static const std::vector<std::string> stability{"contraction_rate",  "energy_ratio",      "beta_stab",
                                                  "metric_condition",  "metric_lambda_min", "metric_lambda_max",
                                                  "violation_fraction"};
  if (std::find(stability.begin(), stability.end(), c) != stability.end()) return "stability/" + c;
  if (starts_with("model_")) return "model/" + c.substr(6);
  if (c == "rollout_length") return "model/" + c;
  return "train/" + c;
}

TensorBoardWriter::TensorBoardWriter(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error(fmt::format("cannot create '{}': {}", dir.string(), ec.message()));
  // The steps already written; a damaged earlier file (not one cut off at its end, which reads
  // whole up to the cut) is left alone with a warning: logging never stops a run from resuming.
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().filename().string().find("tfevents") == std::string::npos) continue;
    try {
      for (const auto& r : read_tfrecords(entry.path())) last_step_ = std::max(last_step_, decode_event(r).step);
    } catch (const InputError& e) {
      spdlog::warn("TensorBoard: {} (its steps may be written again)", e.what());
    }
  }
  const auto now = std::chrono::system_clock::now().time_since_epoch();
  const std::string base =
      fmt::format("events.out.tfevents.{}.{}", std::chrono::duration_cast<std::chrono::seconds>(now).count(), host_name());
  fs::path p = dir / base;
  for (int k = 1; fs::exists(p); ++k) p = dir / fmt::format("{}.{}", base, k);
  path_ = p.string();
  out_.open(path_, std::ios::binary);
  if (!out_) throw Error(fmt::format("cannot write '{}'", path_));
  TbEvent version;
  version.file_version = "brain.Event:2";
  version.step = std::max<int64_t>(last_step_, 0);
  write(version);
}

void TensorBoardWriter::write(TbEvent event) {
  event.wall_time =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  out_ << tfrecord(encode_event(event)) << std::flush;
  if (!out_) throw Error(fmt::format("cannot write '{}'", path_));
}

void TensorBoardWriter::text(const std::string& tag, const std::string& text, int64_t step) {
  TbEvent e;
  e.step = step;
  e.texts.emplace_back(tag, text);
  write(e);
}

void TensorBoardWriter::scalars(const std::vector<std::string>& columns, const std::vector<double>& values,
                                int64_t step) {
  if (columns.size() != values.size()) {
    throw Error(fmt::format("TensorBoardWriter: {} columns but {} values", columns.size(), values.size()));
  }
  if (step <= last_step_) return;  // written by an earlier process of this run
  TbEvent e;
  e.step = step;
  for (size_t i = 0; i < columns.size(); ++i) e.scalars.emplace_back(tensorboard_tag(columns[i]), static_cast<float>(values[i]));
  write(e);
}

}  // namespace cdm::experiments
