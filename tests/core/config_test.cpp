#include "cdm/core/config.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "cdm/core/error.h"
#include "tests/support/temp_dir.h"

namespace cdm::config {
namespace {

using ::testing::HasSubstr;

struct Inner : Section {
  double alpha = 0.95;
  int n = 3;
  bool flag = false;
  std::string mode = "closed";
  void visit(Visitor& v) override {
    v.field("alpha", alpha, "contraction rate", open(0, 1));
    v.field("n", n, "count", at_least(1));
    v.field("flag", flag, "a switch");
    v.field("mode", mode, "loop", {"open", "closed"});
  }
};

struct Outer : Section {
  int64_t steps = 1000;
  Inner inner;
  void visit(Visitor& v) override {
    v.field("steps", steps, "env steps", at_least(0));
    v.section("inner", inner, "inner section");
  }
  void validate() const override {
    if (steps == 7) throw ConfigError("steps must not be 7");
  }
};

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, LoadsYamlAndKeepsDefaults) {
  Outer c;
  apply_yaml(c, YAML::Load("inner: {alpha: 0.5, mode: open}\nsteps: 20"), "test");
  EXPECT_EQ(c.steps, 20);
  EXPECT_DOUBLE_EQ(c.inner.alpha, 0.5);
  EXPECT_EQ(c.inner.mode, "open");
  EXPECT_EQ(c.inner.n, 3);
}

TEST(Config, UnknownKeyListsValidKeysOfItsSection) {
  Outer c;
  const auto msg = error_of([&] { apply_yaml(c, YAML::Load("inner: {alfa: 0.5}"), "f.yaml"); });
  EXPECT_THAT(msg, HasSubstr("unknown config key 'inner.alfa'"));
  EXPECT_THAT(msg, HasSubstr("valid keys of section 'inner': alpha, n, flag, mode"));
  const auto top = error_of([&] { apply_yaml(c, YAML::Load("stpes: 1"), "f.yaml"); });
  EXPECT_THAT(top, HasSubstr("valid keys of the top level: steps, inner"));
}

TEST(Config, WrongTypeAndRangeNameKeyValueAndRange) {
  Outer c;
  EXPECT_THAT(error_of([&] { apply_override(c, "inner.alpha=abc"); }),
              HasSubstr("config key 'inner.alpha': value 'abc' is not a number"));
  EXPECT_THAT(error_of([&] { apply_override(c, "inner.alpha=1.5"); }),
              HasSubstr("config key 'inner.alpha': value 1.5 is out of range (0, 1)"));
  EXPECT_THAT(error_of([&] { apply_override(c, "inner.n=2.5"); }), HasSubstr("value '2.5' is not an integer"));
  EXPECT_THAT(error_of([&] { apply_override(c, "inner.n=0"); }), HasSubstr("out of range >= 1"));
  EXPECT_THAT(error_of([&] { apply_override(c, "inner.flag=maybe"); }), HasSubstr("is not a boolean"));
  EXPECT_THAT(error_of([&] { apply_override(c, "inner.mode=half"); }), HasSubstr("is not one of: open, closed"));
  EXPECT_THAT(error_of([&] { apply_override(c, "inner=3"); }), HasSubstr("is a section"));
  EXPECT_THAT(error_of([&] { apply_override(c, "noequals"); }), HasSubstr("expected key=value"));
  // A failed override leaves the value unchanged.
  EXPECT_DOUBLE_EQ(c.inner.alpha, 0.95);
}

TEST(Config, OverridesAcceptEveryType) {
  Outer c;
  apply_override(c, "inner.alpha=0.25");
  apply_override(c, "inner.flag=true");
  apply_override(c, "steps=1e5");
  apply_override(c, "inner.mode=open");
  EXPECT_DOUBLE_EQ(c.inner.alpha, 0.25);
  EXPECT_TRUE(c.inner.flag);
  EXPECT_EQ(c.steps, 100000);
  EXPECT_EQ(c.inner.mode, "open");
}

TEST(Config, ResolvedYamlRoundTrips) {
  Outer a;
  a.steps = 42;
  a.inner.alpha = 0.1 + 0.2;  // a value needing all digits
  a.inner.mode = "open";
  Outer b;
  apply_yaml(b, YAML::Load(to_yaml(a)), "roundtrip");
  EXPECT_EQ(b.steps, 42);
  EXPECT_EQ(b.inner.alpha, a.inner.alpha);
  EXPECT_EQ(b.inner.mode, "open");
}

TEST(Config, ValidateRunsOnEverySection) {
  Outer c;
  c.steps = 7;
  EXPECT_THAT(error_of([&] { validate_all(c); }), HasSubstr("steps must not be 7"));
}

TEST(Config, FileErrorsNameTheFile) {
  cdm::test::TempDir dir;
  Outer c;
  EXPECT_THAT(error_of([&] { load_file(c, (dir.path() / "missing.yaml").string()); }),
              HasSubstr("cannot be opened"));
  const auto bad = dir.write("bad.yaml", "inner: [1, 2\n");
  EXPECT_THAT(error_of([&] { load_file(c, bad); }), HasSubstr("YAML syntax error"));
  const auto good = dir.write("good.yaml", "steps: 5\n");
  load_file(c, good);
  EXPECT_EQ(c.steps, 5);
}

TEST(Config, ARepeatedKeyIsAnErrorNamingTheKeyAndBothLines) {
  cdm::test::TempDir dir;
  Outer c;
  const auto twice = dir.write("twice.yaml", "steps: 5\ninner:\n  alpha: 0.5\n  n: 2\n  alpha: 0.7\n");
  EXPECT_THAT(error_of([&] { load_file(c, twice); }),
              HasSubstr(twice + ": config key 'inner.alpha' appears twice, on lines 3 and 5"));
  const auto top = dir.write("top.yaml", "steps: 5\nsteps: 6\n");
  EXPECT_THAT(error_of([&] { load_file(c, top); }), HasSubstr("'steps' appears twice, on lines 1 and 2"));
}

// Found by fuzz/config_fuzz.cpp: a key that is a sequence or a mapping escaped as yaml-cpp's
// bad-conversion exception and terminated the program.
TEST(Config, AKeyThatIsNotANameIsAConfigError) {
  cdm::test::TempDir dir;
  Outer c;
  const auto seq = dir.write("seq.yaml", "[]:\n");
  EXPECT_THAT(error_of([&] { load_file(c, seq); }), HasSubstr(seq + ": line 1: a config key must be a name"));
  const auto nested = dir.write("nested.yaml", "steps: 5\ninner:\n  {a: 1}: 2\n");
  EXPECT_THAT(error_of([&] { load_file(c, nested); }), HasSubstr("line 3: a config key must be a name in section 'inner'"));
}

TEST(Config, ValuesListEveryFieldWithItsValue) {
  Outer c;
  c.inner.alpha = 0.5;
  const auto v = values(c);
  ASSERT_EQ(v.size(), 5u);
  EXPECT_EQ(v[0], (std::pair<std::string, std::string>{"steps", "1000"}));
  EXPECT_EQ(v[1], (std::pair<std::string, std::string>{"inner.alpha", "0.5"}));
  EXPECT_EQ(v[3], (std::pair<std::string, std::string>{"inner.flag", "false"}));
  EXPECT_EQ(v[4], (std::pair<std::string, std::string>{"inner.mode", "closed"}));
}

TEST(Config, MarkdownTableAndKeysListEveryField) {
  Outer c;
  const auto table = markdown_table(c);
  EXPECT_THAT(table, HasSubstr("| `inner.alpha` | float | 0.95 | (0, 1) | contraction rate |"));
  EXPECT_THAT(table, HasSubstr("| `inner.mode` | string | closed | open, closed | loop |"));
  EXPECT_EQ(keys(c), (std::vector<std::string>{"steps", "inner.alpha", "inner.n", "inner.flag", "inner.mode"}));
}

}  // namespace
}  // namespace cdm::config

namespace {
struct Renamed : cdm::config::Section {
  int method = 1;
  void visit(cdm::config::Visitor& v) override {
    v.field("method", method, "the new key", cdm::config::any());
    v.renamed("old_method", "sub.method");
  }
};
struct WithRenamed : cdm::config::Section {
  Renamed sub;
  void visit(cdm::config::Visitor& v) override { v.section("sub", sub, "a section"); }
};
}  // namespace

TEST(Config, ARenamedKeyIsAnErrorNamingItsReplacement) {
  WithRenamed c;
  try {
    cdm::config::apply_override(c, "sub.old_method=2");
    FAIL();
  } catch (const cdm::ConfigError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("'sub.old_method' was renamed: use 'sub.method'"));
  }
  cdm::config::apply_override(c, "sub.method=2");
  EXPECT_EQ(c.sub.method, 2);
}
