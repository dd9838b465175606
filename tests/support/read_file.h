#pragma once
// The whole contents of a file as a string ("" when it cannot be opened).

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace cdm::test {

inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace cdm::test
