#include <filesystem>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cdm/core/atomic_file.h"
#include "cdm/core/checksummed_file.h"
#include "cdm/core/error.h"
#include "tests/support/error_of.h"
#include "tests/support/temp_dir.h"

using namespace cdm;
using ::testing::HasSubstr;

namespace {

std::string error_reading(const std::string& path) {
  return test::error_of([&] { read_checksummed(path, "TESTMAG1"); });
}

}  // namespace

TEST(ChecksummedFile, RoundTripsAndReadsUnframedFilesAsTheyAre) {
  cdm::test::TempDir dir;
  const auto path = (dir.path() / "f").string();
  const std::string payload("a\0b payload", 11);
  write_text_atomic(path, checksummed(payload, "TESTMAG1"));
  const auto c = read_checksummed(path, "TESTMAG1");
  EXPECT_TRUE(c.framed);
  EXPECT_EQ(c.payload, payload);
  write_text_atomic(path, "PK older file");
  const auto old = read_checksummed(path, "TESTMAG1");
  EXPECT_FALSE(old.framed);
  EXPECT_EQ(old.payload, "PK older file");
}

TEST(ChecksummedFile, AFlippedByteOrATruncationIsRefusedNamingTheFile) {
  cdm::test::TempDir dir;
  const auto path = (dir.path() / "ckpt.pt").string();
  const std::string framed = checksummed(std::string(1000, 'z'), "TESTMAG1");
  auto flipped = framed;
  flipped[500] ^= 0x40;
  write_text_atomic(path, flipped);
  EXPECT_THAT(error_reading(path), HasSubstr("ckpt.pt"));
  EXPECT_THAT(error_reading(path), HasSubstr("checksum"));
  write_text_atomic(path, framed.substr(0, 700));
  EXPECT_THAT(error_reading(path), HasSubstr("truncated"));
  write_text_atomic(path, framed.substr(0, 10));
  EXPECT_THAT(error_reading(path), HasSubstr("truncated"));
  EXPECT_THAT(error_reading((dir.path() / "missing").string()), HasSubstr("missing"));
}
