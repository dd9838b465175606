#include "experiments/csv.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <istream>
#include <sstream>

#include <fmt/format.h>

#include "cdm/core/error.h"

namespace cdm::experiments {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

// Parses one field; returns false when it is not a finite number.
bool parse_double(const std::string& field, double& out) {
  const std::string t = trim(field);
  if (t.empty()) return false;
  char* end = nullptr;
  errno = 0;
  out = std::strtod(t.c_str(), &end);
  if (end != t.c_str() + t.size() || errno == ERANGE) return false;
  return std::isfinite(out);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> fields;
  std::string f;
  std::stringstream ss(line);
  while (std::getline(ss, f, ',')) fields.push_back(f);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

// A column name: starts with a letter or '_' and is no spelling of a number (`nan`, `inf` and
// `infinity` are values that failed, not names).
bool is_name(const std::string& field) {
  const std::string t = trim(field);
  if (t.empty() || !(std::isalpha(static_cast<unsigned char>(t[0])) || t[0] == '_')) return false;
  char* end = nullptr;
  std::strtod(t.c_str(), &end);
  return end != t.c_str() + t.size();
}

// A header names every column.
bool is_header(const std::vector<std::string>& fields) {
  for (const auto& f : fields) {
    if (!is_name(f)) return false;
  }
  return true;
}

}  // namespace

std::vector<double> parse_number_list(const std::string& text, const std::string& what) {
  std::vector<double> values;
  const auto fields = split(text);
  if (fields.empty()) throw InputError(fmt::format("{}: empty list", what));
  for (size_t i = 0; i < fields.size(); ++i) {
    double v = 0;
    if (!parse_double(fields[i], v)) {
      throw InputError(fmt::format("{}: value {} ('{}') is not a finite number", what, i + 1, trim(fields[i])));
    }
    values.push_back(v);
  }
  return values;
}

std::vector<std::vector<double>> read_numeric_csv(std::istream& in, size_t columns, const std::string& source) {
  std::vector<std::vector<double>> rows;
  std::string line;
  size_t line_no = 0;
  bool first_content = true;
  while (std::getline(in, line)) {
    ++line_no;
    if (trim(line).empty()) continue;
    const auto fields = split(trim(line));
    std::vector<double> row;
    row.reserve(fields.size());
    bool numeric = true;
    size_t bad = 0;
    for (size_t i = 0; i < fields.size(); ++i) {
      double v = 0;
      if (!parse_double(fields[i], v)) {
        numeric = false;
        bad = i;
        break;
      }
      row.push_back(v);
    }
    if (!numeric) {
      if (first_content && is_header(fields)) {
        first_content = false;
        if (fields.size() != columns) {
          throw InputError(fmt::format("{}: line {}: header has {} columns, expected {}", source, line_no,
                                       fields.size(), columns));
        }
        continue;
      }
      throw InputError(fmt::format("{}: line {}: column {} ('{}') is not a finite number", source, line_no, bad + 1,
                                   trim(fields[bad])));
    }
    first_content = false;
    if (row.size() != columns) {
      throw InputError(fmt::format("{}: line {}: {} columns, expected {}", source, line_no, row.size(), columns));
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

std::vector<std::vector<double>> read_numeric_csv_file(const std::string& path, size_t columns) {
  if (std::filesystem::is_directory(path)) throw InputError(fmt::format("'{}' is a directory, not a CSV file", path));
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("cannot open '{}'", path));
  auto rows = read_numeric_csv(in, columns, path);
  if (in.bad()) throw InputError(fmt::format("cannot read '{}'", path));
  if (rows.empty()) throw InputError(fmt::format("'{}' holds no rows of numbers (empty, or a header alone)", path));
  return rows;
}

}  // namespace cdm::experiments
