#include <sys/resource.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cdm/core/atomic_file.h"
#include "cdm/core/error.h"
#include "tests/support/temp_dir.h"

using namespace cdm;
namespace fs = std::filesystem;

namespace {
std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

TEST(AtomicFile, ReplacesTheFileAndLeavesNoTemporary) {
  cdm::test::TempDir dir;
  const auto path = (dir.path() / "a.txt").string();
  write_text_atomic(path, "one");
  write_text_atomic(path, "two");
  EXPECT_EQ(read(path), "two");
  EXPECT_FALSE(fs::exists(path + ".tmp"));
}

TEST(AtomicFile, AFailedWriteKeepsTheOldFileAndNamesIt) {
  cdm::test::TempDir dir;
  const auto path = (dir.path() / "a.txt").string();
  write_text_atomic(path, "old");
  try {
    write_file_atomic(path, [](const std::string& tmp) {
      std::ofstream(tmp) << "half";
      throw std::runtime_error("disk full");
    });
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("a.txt.tmp"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("disk full"));
  }
  EXPECT_EQ(read(path), "old");
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  EXPECT_THROW(write_text_atomic((dir.path() / "no" / "such" / "dir.txt").string(), "x"), Error);
}

TEST(AtomicFile, AFullDiskIsAnErrorNamingTheFileAndKeepsTheOldContent) {
  // RLIMIT_FSIZE makes writes past 64 KiB fail with EFBIG, as a full disk fails them with ENOSPC.
  cdm::test::TempDir dir;
  const auto path = (dir.path() / "big.bin").string();
  write_text_atomic(path, "old");
  struct rlimit old_limit {};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old_limit), 0);
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  struct rlimit small = old_limit;
  small.rlim_cur = 64 * 1024;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
  std::string message;
  try {
    write_text_atomic(path, std::string(1 << 20, 'x'));
  } catch (const Error& e) {
    message = e.what();
  }
  setrlimit(RLIMIT_FSIZE, &old_limit);
  std::signal(SIGXFSZ, old_handler);
  EXPECT_THAT(message, ::testing::HasSubstr("big.bin.tmp"));
  EXPECT_THAT(message, ::testing::HasSubstr("too large"));
  EXPECT_EQ(read(path), "old");
  EXPECT_FALSE(fs::exists(path + ".tmp"));
}
