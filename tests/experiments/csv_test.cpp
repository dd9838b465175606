#include "experiments/csv.h"

#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cdm/core/error.h"

namespace cdm::experiments {
namespace {

using ::testing::HasSubstr;

std::string error_of(const std::string& text, size_t cols) {
  std::istringstream in(text);
  try {
    read_numeric_csv(in, cols, "a.csv");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Csv, ReadsRowsWithOptionalHeader) {
  std::istringstream a("u0,u1\n1,2\n\n-0.5, 3e-2\n");
  const auto rows = read_numeric_csv(a, 2, "a.csv");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1], (std::vector<double>{-0.5, 0.03}));
  std::istringstream b("0.25\n");
  EXPECT_EQ(read_numeric_csv(b, 1, "b.csv").size(), 1u);
}

TEST(Csv, ErrorsNameTheLine) {
  EXPECT_THAT(error_of("1,2\n3\n", 2), HasSubstr("a.csv: line 2: 1 columns, expected 2"));
  EXPECT_THAT(error_of("1,2\n3,x\n", 2), HasSubstr("a.csv: line 2: column 2 ('x') is not a finite number"));
  EXPECT_THAT(error_of("a\n1\nnan\n", 1), HasSubstr("line 3"));
  EXPECT_THAT(error_of("1,,2\n", 3), HasSubstr("line 1: column 2"));
  EXPECT_THAT(error_of("u0,u1,u2\n1\n", 1), HasSubstr("header has 3 columns"));
}

TEST(Csv, NumberListsRejectGarbage) {
  EXPECT_EQ(parse_number_list("1, 2.5,-3", "x"), (std::vector<double>{1, 2.5, -3}));
  EXPECT_THROW(parse_number_list("1,abc", "x"), InputError);
  EXPECT_THROW(parse_number_list("1,", "x"), InputError);
  EXPECT_THROW(parse_number_list("inf", "x"), InputError);
}

}  // namespace
}  // namespace cdm::experiments
