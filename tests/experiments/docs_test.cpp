// The front page and the documents cannot drift from the repository and the program: every relative
// link and every repository path they name exists, docs/config.md is `cdm config --markdown`, and the
// README's tour runs.

#include <cstdlib>
#include <filesystem>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "experiments/algorithms.h"
#include "tests/support/read_file.h"
#include "tests/support/run_cli.h"
#include "tests/support/temp_dir.h"

namespace fs = std::filesystem;
using cdm::test::read_file;

namespace {

const fs::path kSource = CDM_SOURCE_DIR;

// README.md, CHANGELOG.md and every docs/*.md.
std::vector<fs::path> documents() {
  std::vector<fs::path> docs{kSource / "README.md", kSource / "CHANGELOG.md"};
  for (const auto& e : fs::directory_iterator(kSource / "docs"))
    if (e.path().extension() == ".md") docs.push_back(e.path());
  return docs;
}

// The text without its fenced code blocks (their contents are commands and output, not links).
std::string without_code_blocks(const std::string& text) {
  std::istringstream in(text);
  std::string line, out;
  bool fenced = false;
  while (std::getline(in, line)) {
    if (line.rfind("```", 0) == 0) {
      fenced = !fenced;
      continue;
    }
    if (!fenced) out += line + "\n";
  }
  return out;
}

// GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens.
std::string anchor_of(const std::string& heading) {
  std::string a;
  for (unsigned char c : heading) {
    if (std::isalnum(c) || c == '-' || c == '_') {
      a += static_cast<char>(std::tolower(c));
    } else if (c == ' ') {
      a += '-';
    } else if (c >= 0x80) {
      a += static_cast<char>(c);  // letters beyond ASCII stay (GitHub keeps them)
    }
  }
  return a;
}

std::set<std::string> anchors_of(const fs::path& md) {
  std::set<std::string> anchors;
  std::istringstream in(without_code_blocks(read_file(md)));
  std::string line;
  static const std::regex heading(R"(^#+\s+(.*?)\s*$)");
  std::smatch m;
  while (std::getline(in, line))
    if (std::regex_match(line, m, heading)) anchors.insert(anchor_of(m[1].str()));
  return anchors;
}

// A path named in backticks that should exist: it starts at one of the repository's top-level
// folders, holds only path characters (a pattern such as `experiments/configs/<algo>/` is not
// taken for a path) and ends with a file extension or a slash.
bool names_a_repository_path(const std::string& s) {
  static const std::regex path(
      R"(^(cdm|envs|baselines|experiments|tests|bench|fuzz|cmake|docs)/[A-Za-z0-9_./-]*(\.[a-z]+|/)$)");
  return std::regex_match(s, path);
}

}  // namespace

TEST(Docs, EveryRelativeLinkAndRepositoryPathExists) {
  static const std::regex link(R"(\]\(([^)\s]+)\))");
  static const std::regex code(R"(`([^`\s]+)`)");
  int links = 0, paths = 0;
  for (const auto& doc : documents()) {
    ASSERT_TRUE(fs::exists(doc)) << doc;
    const auto text = without_code_blocks(read_file(doc));
    const auto name = fs::relative(doc, kSource).string();
    for (std::sregex_iterator it(text.begin(), text.end(), link), end; it != end; ++it) {
      const std::string target = (*it)[1].str();
      if (target.rfind("http://", 0) == 0 || target.rfind("https://", 0) == 0 || target.rfind("mailto:", 0) == 0)
        continue;
      ++links;
      const auto hash = target.find('#');
      const std::string file = target.substr(0, hash);
      const fs::path resolved = file.empty() ? doc : (doc.parent_path() / file).lexically_normal();
      EXPECT_TRUE(fs::exists(resolved)) << name << " links to " << target << ", which does not exist";
      if (hash != std::string::npos && fs::exists(resolved) && resolved.extension() == ".md") {
        const auto anchor = target.substr(hash + 1);
        EXPECT_EQ(anchors_of(resolved).count(anchor), 1u)
            << name << " links to " << target << ": no heading of " << resolved.filename().string()
            << " has the anchor #" << anchor;
      }
    }
    for (std::sregex_iterator it(text.begin(), text.end(), code), end; it != end; ++it) {
      const std::string p = (*it)[1].str();
      if (!names_a_repository_path(p)) continue;
      ++paths;
      EXPECT_TRUE(fs::exists(kSource / p)) << name << " names `" << p << "`, which is not in the repository";
    }
  }
  EXPECT_GT(links, 20);  // the check read the documents
  EXPECT_GT(paths, 50);
}

TEST(Docs, ConfigMdIsCdmConfigMarkdown) {
  const auto tables = cdm::test::run_cli({"config", "--markdown"});
  ASSERT_EQ(tables.code, 0) << tables.err;
  for (const auto& algo : cdm::experiments::algorithm_names())
    EXPECT_THAT(tables.out, ::testing::HasSubstr("`--algo " + algo + "`"));
  const auto doc = read_file(kSource / "docs" / "config.md");
  // The file is its introduction followed by exactly the program's output.
  ASSERT_GE(doc.size(), tables.out.size());
  EXPECT_EQ(doc.substr(doc.size() - tables.out.size()), tables.out)
      << "docs/config.md differs from `cdm config --markdown`; regenerate it";
  const auto intro = doc.substr(0, doc.size() - tables.out.size());
  EXPECT_EQ(intro.find("| "), std::string::npos) << "docs/config.md has a table that the program does not print";
}

// The commands of the README's tour (but `tensorboard`), at tiny budgets: `--steps N` becomes 400,
// `--episodes N` 2,
// a certificate samples little, a sweep of a grid file runs its `smoke` scale, and paths of the
// repository are read from the source tree while runs are written to a temporary directory.
TEST(Readme, TheTourCommandsRun) {
  const auto readme = read_file(kSource / "README.md");
  const auto tour_at = readme.find("## A short tour");
  ASSERT_NE(tour_at, std::string::npos);
  const auto open = readme.find("```sh\n", tour_at);
  const auto close = readme.find("```", open + 6);
  ASSERT_NE(close, std::string::npos);
  std::istringstream block(readme.substr(open + 6, close - open - 6));
  cdm::test::TempDir tmp;
  const fs::path cdm = fs::path(CDM_BINARY_DIR) / "bin" / "cdm";
  std::string line;
  int commands = 0;
  while (std::getline(block, line)) {
    line = line.substr(0, line.find(" #"));
    std::istringstream words(line);
    std::vector<std::string> args;
    for (std::string w; words >> w;) args.push_back(w);
    if (args.empty()) continue;
    if (args[0] == "tensorboard") continue;  // shown, not run: TensorBoard is not a Debian package
    ASSERT_EQ(args[0], "build/bin/cdm") << "a tour line that is not a cdm command: " << line;
    std::string command = cdm.string();
    const bool is_sweep = args.size() > 1 && args[1] == "sweep";
    const bool is_certify = args.size() > 1 && args[1] == "certify";
    bool dry_run = false;
    for (size_t i = 1; i < args.size(); ++i) {
      std::string a = args[i];
      if (args[i - 1] == "--steps") a = "400";
      if (args[i - 1] == "--episodes") a = "2";
      if (a == "--dry-run") dry_run = true;
      if (fs::exists(kSource / a) && a.find('/') != std::string::npos) a = (kSource / a).string();
      command += " '" + a + "'";
    }
    if (is_certify) command += " --samples 500 --directions 4 --pairs 4 --basin-starts 8 --horizon 10";
    if (is_sweep && !dry_run) command += " --scale smoke";
    const auto log = tmp.path() / ("command" + std::to_string(commands) + ".log");
    const int rc = std::system(("cd '" + tmp.path().string() + "' && " + command + " > '" + log.string() + "' 2>&1").c_str());
    EXPECT_EQ(rc, 0) << line << "\n" << command << "\n" << read_file(log);
    ++commands;
  }
  EXPECT_GE(commands, 8);
  EXPECT_TRUE(fs::exists(tmp.path() / "runs" / "pendulum-cdm-s0" / "report" / "report.md"));
  EXPECT_TRUE(fs::exists(tmp.path() / "runs" / "pendulum-cdm-s0" / "certificate.json"));
  EXPECT_TRUE(fs::exists(tmp.path() / "runs" / "pendulum-cdm-s0" / "videos" / "rl-video-episode-1.mp4"));
  EXPECT_TRUE(fs::exists(tmp.path() / "sweeps" / "quick" / "report" / "report.md"));
}
