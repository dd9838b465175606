#include "cdm/core/progress.h"

#include <cstdio>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace cdm {
namespace {

std::string read_all(std::FILE* f) {
  std::rewind(f);
  std::string s;
  char buf[512];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) s.append(buf, n);
  return s;
}

TEST(Progress, PlainLinesWhenNotATerminal) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  {
    Progress p(100, "train", f, 1000.0);
    EXPECT_FALSE(p.is_tty());
    p.update(10, "return -150");
    p.update(20, "return -140");  // within the interval: not printed
    p.finish("done");
  }
  const auto text = read_all(f);
  std::fclose(f);
  EXPECT_THAT(text, ::testing::HasSubstr("train: 10/100 (10%)"));
  EXPECT_THAT(text, ::testing::HasSubstr("return -150"));
  EXPECT_THAT(text, ::testing::Not(::testing::HasSubstr("return -140")));
  EXPECT_THAT(text, ::testing::HasSubstr("train: 100/100 (100%)"));
  EXPECT_EQ(text.find('\r'), std::string::npos);
}

TEST(Progress, FormatsDurations) {
  EXPECT_EQ(format_duration(5), "0:05");
  EXPECT_EQ(format_duration(3725), "1:02:05");
  EXPECT_EQ(format_duration(-1), "?");
}

}  // namespace
}  // namespace cdm
