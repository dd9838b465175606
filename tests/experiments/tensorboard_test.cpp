// TensorBoard event files: CRC-32C, the TFRecord framing, the Event encoding read back, the tags of
// metrics.csv columns, and a run's files (the config as text, every evaluation, off by config).

#include <cmath>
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

