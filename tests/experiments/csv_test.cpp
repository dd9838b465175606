#include "experiments/csv.h"

#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cdm/core/error.h"
#include "tests/support/error_of.h"
#include "tests/support/temp_dir.h"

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

TEST(Csv, AFirstLineWithABadValueIsAnErrorNotAHeader) {
  // nan, inf and 1e400 are values that failed, not column names.
  EXPECT_THAT(error_of("nan\n0.5\n", 1), HasSubstr("a.csv: line 1: column 1 ('nan') is not a finite number"));
  EXPECT_THAT(error_of("1e400\n0.5\n", 1), HasSubstr("line 1: column 1 ('1e400')"));
  EXPECT_THAT(error_of("inf,u1\n0.5,1\n", 2), HasSubstr("line 1: column 1 ('inf')"));
  EXPECT_THAT(error_of("0.5,abc\n0.5,1\n", 2), HasSubstr("line 1: column 2 ('abc')"));
  EXPECT_THAT(error_of("-x\n0.5\n", 1), HasSubstr("line 1"));
  // Names are a header.
  std::istringstream named("torque\n0.5\n");
  EXPECT_EQ(read_numeric_csv(named, 1, "a.csv").size(), 1u);
}

TEST(Csv, AFileWithoutRowsOrADirectoryIsAnError) {
  cdm::test::TempDir dir;
  const auto path = (dir.path() / "actions.csv").string();
  const auto file_error = [&](const std::string& text) {
    { std::ofstream(path) << text; }
    return test::error_of([&] { read_numeric_csv_file(path, 1); });
  };
  EXPECT_THAT(file_error(""), HasSubstr("holds no rows"));
  EXPECT_THAT(file_error("torque\n"), HasSubstr("holds no rows"));
  EXPECT_THAT(file_error("\n\n"), HasSubstr(path));
  EXPECT_THAT(file_error("abc"), HasSubstr("holds no rows"));
  EXPECT_THAT(test::error_of([&] { read_numeric_csv_file(dir.path().string(), 1); }), HasSubstr("is a directory"));
  EXPECT_EQ(file_error("0.5\n").size(), 0u);
}

TEST(Csv, NumberListsRejectGarbage) {
  EXPECT_EQ(parse_number_list("1, 2.5,-3", "x"), (std::vector<double>{1, 2.5, -3}));
  EXPECT_THROW(parse_number_list("1,abc", "x"), InputError);
  EXPECT_THROW(parse_number_list("1,", "x"), InputError);
  EXPECT_THROW(parse_number_list("inf", "x"), InputError);
}

}  // namespace
}  // namespace cdm::experiments
