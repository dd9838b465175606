#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cdm/core/file_lock.h"
#include "tests/support/temp_dir.h"

using namespace cdm;
namespace fs = std::filesystem;

TEST(FileLock, ASecondHolderIsRefusedWithTheFirstsPid) {
  cdm::test::TempDir dir;
  const auto path = (dir.path() / "lock").string();
  FileLock first(path);
  try {
    FileLock second(path);
    FAIL() << "a second lock was granted";
  } catch (const LockedError& e) {
    EXPECT_EQ(e.holder(), static_cast<long>(::getpid()));
    EXPECT_THAT(e.what(), ::testing::HasSubstr(std::to_string(::getpid())));
  }
}

TEST(FileLock, IsFreeAgainOnceReleased) {
  cdm::test::TempDir dir;
  const auto path = (dir.path() / "lock").string();
  { FileLock first(path); }
  EXPECT_NO_THROW(FileLock again(path));
}

TEST(FileLock, TheLockOfADeadProcessDoesNotBlock) {
  cdm::test::TempDir dir;
  const auto path = (dir.path() / "lock").string();
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    FileLock held(path);
    ::_exit(9);  // dies holding it, as a killed run does
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 9);
  std::ifstream in(path);
  long written = 0;
  in >> written;
  EXPECT_EQ(written, static_cast<long>(child));  // its PID is still in the file
  EXPECT_NO_THROW(FileLock mine(path));
}
