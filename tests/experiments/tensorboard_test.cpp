// TensorBoard event files: CRC-32C, the TFRecord framing, the Event encoding read back, the tags of
// metrics.csv columns, and a run's files (the config as text, every evaluation, off by config).

#include <cmath>
#include <csignal>
#include <cstdlib>
#include <map>
#include <regex>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cdm/core/error.h"
#include "experiments/run.h"
#include "experiments/tensorboard.h"
#include "tests/support/metrics_rows.h"
#include "tests/support/read_file.h"
#include "tests/support/temp_dir.h"
#include "tests/support/tiny_config.h"

namespace fs = std::filesystem;
using namespace cdm;
using namespace cdm::experiments;
using ::testing::HasSubstr;

TEST(TensorBoard, Crc32cMatchesTheStandardCheckValue) {
  EXPECT_EQ(crc32c("123456789", 9), 0xE3069283u);  // CRC-32C's catalogued check value
  EXPECT_EQ(crc32c("", 0), 0u);
  const uint32_t c = crc32c("123456789", 9);
  EXPECT_EQ(masked_crc32c("123456789", 9), ((c >> 15) | (c << 17)) + 0xA282EAD8u);
}

TEST(TensorBoard, AnEventReadsBackWithItsScalarsAndText) {
  TbEvent e;
  e.wall_time = 1766400000.25;
  e.step = 123456789012;
  e.scalars = {{"eval/return", -147.25f}, {"loss/q", 0.5f}};
  e.texts = {{"config", "    algo: cdm\n"}};
  const auto bytes = encode_event(e);
  const auto d = decode_event(bytes);
  EXPECT_EQ(d.wall_time, e.wall_time);
  EXPECT_EQ(d.step, e.step);
  EXPECT_EQ(d.scalars, e.scalars);
  EXPECT_EQ(d.texts, e.texts);
  TbEvent v;
  v.file_version = "brain.Event:2";
  EXPECT_EQ(decode_event(encode_event(v)).file_version, "brain.Event:2");
  // The wire format itself: field 1 (wall_time) as a fixed64, then field 2 (step) as a varint.
  ASSERT_GE(bytes.size(), 9u);
  EXPECT_EQ(static_cast<uint8_t>(bytes[0]), 0x09);  // (1 << 3) | 1
  EXPECT_EQ(static_cast<uint8_t>(bytes[9]), 0x10);  // (2 << 3) | 0
  EXPECT_THROW(decode_event(bytes.substr(0, bytes.size() - 3)), InputError);
}

TEST(TensorBoard, RecordsAreFramedAndATruncatedTailIsDropped) {
  cdm::test::TempDir tmp;
  const auto a = tfrecord("first"), b = tfrecord("second record");
  ASSERT_EQ(a.size(), 8u + 4u + 5u + 4u);
  uint64_t n;
  std::memcpy(&n, a.data(), 8);
  EXPECT_EQ(n, 5u);
  const auto path = tmp.path() / "events.out.tfevents.1.host";
  std::ofstream(path, std::ios::binary) << a << b << b.substr(0, 15);  // a writer killed mid-record
  EXPECT_EQ(read_tfrecords(path), (std::vector<std::string>{"first", "second record"}));
  std::string damaged = a + b;
  damaged[a.size() + 14] ^= 1;  // a byte of the second record's data
  std::ofstream(path, std::ios::binary | std::ios::trunc) << damaged;
  try {
    read_tfrecords(path);
    FAIL() << "a damaged record was read";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("fails its CRC"));
    EXPECT_THAT(e.what(), HasSubstr(path.string()));
  }
}

TEST(TensorBoard, ColumnsAreTaggedByKind) {
  EXPECT_EQ(tensorboard_tag("eval_return"), "eval/return");
  EXPECT_EQ(tensorboard_tag("eval_return_std"), "eval/return_std");
  EXPECT_EQ(tensorboard_tag("eval_cost"), "eval/cost");
  EXPECT_EQ(tensorboard_tag("train_return"), "train/return");
  EXPECT_EQ(tensorboard_tag("q_loss"), "loss/q");
  EXPECT_EQ(tensorboard_tag("cost_value_loss"), "loss/cost_value");
  EXPECT_EQ(tensorboard_tag("energy_ratio"), "stability/energy_ratio");
  EXPECT_EQ(tensorboard_tag("beta_stab"), "stability/beta_stab");
  EXPECT_EQ(tensorboard_tag("wall_s"), "time/wall_s");
  EXPECT_EQ(tensorboard_tag("plan_ms"), "time/plan_ms");
  EXPECT_EQ(tensorboard_tag("model_val_mse"), "model/val_mse");
  EXPECT_EQ(tensorboard_tag("rollout_length"), "model/rollout_length");
  EXPECT_EQ(tensorboard_tag("entropy_alpha"), "train/entropy_alpha");
  EXPECT_EQ(tensorboard_tag("env_steps"), "progress/env_steps");
}

TEST(TensorBoard, ARunWritesItsConfigAndEveryEvaluation) {
  cdm::test::TempDir tmp;
  auto cfg = test::tiny_config();
  cfg.steps = 500;
  RunOptions o;
  o.out_dir = (tmp.path() / "run").string();
  o.progress = false;
  train_run(cfg, o);
  const auto events = read_event_dir(tmp.path() / "run" / "tb");
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.front().file_version, "brain.Event:2");
  int texts = 0;
  std::vector<int64_t> steps;
  std::vector<float> returns;
  for (const auto& e : events) {
    for (const auto& [tag, text] : e.texts) {
      EXPECT_EQ(tag, "config");
      EXPECT_THAT(text, HasSubstr("    algo: \"cdm\"\n    steps: 500\n"));
      EXPECT_EQ(e.step, 0);
      ++texts;
    }
    for (const auto& [tag, v] : e.scalars) {
      if (tag == "eval/return") {
        steps.push_back(e.step);
        returns.push_back(v);
      }
    }
  }
  EXPECT_EQ(texts, 1);
  // One value per metrics.csv row, at its env steps, equal to it in float precision.
  std::ifstream csv(tmp.path() / "run" / "metrics.csv");
  std::string line;
  std::getline(csv, line);
  size_t i = 0;
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    ASSERT_LT(i, steps.size());
    EXPECT_EQ(steps[i], std::stoll(f[1]));
    EXPECT_NEAR(returns[i], std::stod(f[3]), 1e-5 * std::abs(std::stod(f[3])));  // metrics.csv prints 6 digits
    ++i;
  }
  EXPECT_EQ(i, steps.size());

  // Off by config: no directory.
  cfg.log.tensorboard = false;
  o.out_dir = (tmp.path() / "quiet").string();
  train_run(cfg, o);
  EXPECT_FALSE(fs::exists(tmp.path() / "quiet" / "tb"));
  EXPECT_TRUE(fs::exists(tmp.path() / "quiet" / "metrics.csv"));
}

TEST(TensorBoard, ADamagedEarlierFileDoesNotStopANewWriter) {
  cdm::test::TempDir tmp;
  const auto dir = tmp.path() / "tb";
  fs::create_directories(dir);
  TbEvent e;
  e.step = 500;
  e.scalars = {{"eval/return", 1.0f}};
  std::string damaged = tfrecord(encode_event(e));
  damaged[14] ^= 1;  // a byte of the event
  std::ofstream(dir / "events.out.tfevents.1.host", std::ios::binary) << damaged;
  TensorBoardWriter w(dir);
  EXPECT_TRUE(w.first());  // nothing readable before it
  w.scalars({"eval_return"}, {2.0}, 100);
  const auto records = read_tfrecords(w.path());
  ASSERT_EQ(records.size(), 2u);  // the file version, the scalar
  EXPECT_EQ(decode_event(records[1]).scalars.at(0).second, 2.0f);
}


namespace {

// CRC-32C bit by bit (the reflected Castagnoli polynomial 0x82F63B78), a second implementation
// beside the table-driven one of experiments/tensorboard.cpp.
uint32_t crc32c_bitwise(const std::string& s) {
  uint32_t crc = 0xFFFFFFFFu;
  for (unsigned char c : s) {
    crc ^= c;
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0x82F63B78u & (0u - (crc & 1u)));
  }
  return ~crc;
}

uint32_t masked(uint32_t c) { return ((c >> 15) | (c << 17)) + 0xA282EAD8u; }

template <typename T>
T little_endian(const std::string& s, size_t at) {
  T v = 0;
  for (size_t i = 0; i < sizeof(T); ++i) v |= static_cast<T>(static_cast<unsigned char>(s[at + i])) << (8 * i);
  return v;
}

// The records of an event file, their framing checked with crc32c_bitwise.
std::vector<std::string> framed_records(const fs::path& file) {
  const std::string bytes = read_file(file);
  std::vector<std::string> records;
  size_t at = 0;
  while (at < bytes.size()) {
    EXPECT_LE(at + 12, bytes.size());
    const auto length = little_endian<uint64_t>(bytes, at);
    EXPECT_EQ(little_endian<uint32_t>(bytes, at + 8), masked(crc32c_bitwise(bytes.substr(at, 8)))) << file;
    std::string data = bytes.substr(at + 12, length);
    EXPECT_EQ(little_endian<uint32_t>(bytes, at + 12 + length), masked(crc32c_bitwise(data))) << file;
    records.push_back(std::move(data));
    at += 12 + length + 4;
  }
  return records;
}

// TensorFlow's event.proto and summary.proto (tensorflow/core/util/event.proto,
// tensorflow/core/framework/summary.proto, tensor.proto, tensor_shape.proto), the fields a
// TensorBoard scalar and text summary use, with their published numbers.
constexpr const char* kEventProto = R"(syntax = "proto3";
package tensorflow;
message TensorShapeProto { message Dim { int64 size = 1; string name = 2; } repeated Dim dim = 2; bool unknown_rank = 3; }
message TensorProto { int32 dtype = 1; TensorShapeProto tensor_shape = 2; int32 version_number = 3;
                      bytes tensor_content = 4; repeated bytes string_val = 8; }
message SummaryMetadata { message PluginData { string plugin_name = 1; bytes content = 2; }
                          PluginData plugin_data = 1; string display_name = 2; string summary_description = 3; }
message Summary { message Value { string node_name = 7; string tag = 1; SummaryMetadata metadata = 9;
                                  oneof value { float simple_value = 2; bytes obsolete_old_style_histogram = 3;
                                                TensorProto tensor = 8; } }
                  repeated Value value = 1; }
message Event { double wall_time = 1; int64 step = 2;
                oneof what { string file_version = 3; bytes graph_def = 4; Summary summary = 5; } }
)";

}  // namespace

// An independent reading of a stopped and resumed run's event files: the framing's CRC-32C by a
// second implementation, the payloads by protoc --decode against the published field numbers. Every
// metrics.csv value is there once, at its env step, under its tag.
TEST(TensorBoard, ProtocReadsAStoppedAndResumedRunsFilesAsItsMetrics) {
  EXPECT_EQ(crc32c_bitwise("123456789"), 0xE3069283u);
  cdm::test::TempDir tmp;
  auto cfg = test::tiny_config();
  cfg.steps = 500;
  RunOptions o;
  o.out_dir = (tmp.path() / "run").string();
  o.progress = false;
  o.on_evaluation = [](int64_t iteration, int64_t) {
    if (iteration == 2) request_stop(SIGTERM);
  };
  EXPECT_THROW(train_run(cfg, o), InterruptedError);
  o.on_evaluation = nullptr;
  o.resume = true;
  auto request = make_run_config("cdm");
  request.steps = 0;
  train_run(request, o);

  const auto proto = tmp.path() / "event.proto";
  std::ofstream(proto) << kEventProto;
  std::map<int64_t, std::map<std::string, double>> logged;  // step → tag → value
  int files = 0, texts = 0;
  for (const auto& f : fs::directory_iterator(tmp.path() / "run" / "tb")) {
    ++files;
    int i = 0;
    for (const auto& record : framed_records(f.path())) {
      const auto payload = tmp.path() / ("record" + std::to_string(files) + "_" + std::to_string(i++));
      std::ofstream(payload, std::ios::binary) << record;
      const auto decoded = tmp.path() / "decoded.txt";
      const std::string cmd = "protoc --proto_path='" + tmp.path().string() + "' --decode=tensorflow.Event event.proto < '" +
                              payload.string() + "' > '" + decoded.string() + "' 2>&1";
      ASSERT_EQ(std::system(cmd.c_str()), 0) << read_file(decoded);
      const std::string text = read_file(decoded);
      if (text.find("file_version: \"brain.Event:2\"") != std::string::npos) continue;
      std::smatch m;
      // proto3's text format leaves out a field at its default: no `step` line is step 0.
      const int64_t step = std::regex_search(text, m, std::regex(R"((^|\n)step: (\d+)\n)")) ? std::stoll(m[2]) : 0;
      if (text.find("plugin_name: \"text\"") != std::string::npos) {
        EXPECT_EQ(step, 0);
        EXPECT_THAT(text, HasSubstr("tag: \"config\""));
        ++texts;
        continue;
      }
      EXPECT_EQ(logged.count(step), 0u) << "step " << step << " written twice";
      const std::regex value(R"(tag: \"([^\"]+)\"\s+simple_value: (\S+))");
      for (std::sregex_iterator it(text.begin(), text.end(), value), end; it != end; ++it) {
        const std::string v = (*it)[2];
        logged[step][(*it)[1]] = v == "nan" ? std::nan("") : std::stod(v);
      }
    }
  }
  EXPECT_EQ(files, 2);
  EXPECT_EQ(texts, 1);
  std::ifstream csv(tmp.path() / "run" / "metrics.csv");
  std::string line;
  std::getline(csv, line);
  std::vector<std::string> columns;
  {
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) columns.push_back(x);
  }
  size_t rows = 0;
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    if (line.back() == ',') f.emplace_back();
    const int64_t step = std::stoll(f[1]);
    ASSERT_EQ(logged.count(step), 1u) << "no event at step " << step;
    const auto& at = logged[step];
    for (size_t c = 0; c < columns.size(); ++c) {
      const std::string tag = tensorboard_tag(columns[c]);
      ASSERT_EQ(at.count(tag), 1u) << tag << " missing at step " << step;
      if (columns[c] == "wall_s") continue;  // the resumed run's wall clock
      const double want = f[c].empty() ? std::nan("") : std::stod(f[c]);
      if (std::isnan(want)) {
        EXPECT_TRUE(std::isnan(at.at(tag))) << tag;
      } else {
        EXPECT_NEAR(at.at(tag), want, 1e-5 * std::max(1.0, std::abs(want))) << tag << " at step " << step;
      }
    }
    ++rows;
  }
  EXPECT_EQ(rows, logged.size());
  EXPECT_EQ(rows, 5u);
}
