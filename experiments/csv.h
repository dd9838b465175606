#pragma once
// Numeric CSV input: action files and comma-separated vectors on the command line.

#include <iosfwd>
#include <string>
#include <vector>

namespace cdm::experiments {

// Parses "v0,v1,..." into finite numbers; throws cdm::InputError naming `what`
// and the offending field.
std::vector<double> parse_number_list(const std::string& text, const std::string& what);

// Reads rows of `columns` finite numbers. An optional first line of column names
// (each starting with a letter or '_', none a spelling of a number such as nan,
// inf or 1e400) is a header and is skipped; any other line with a field that is
// not a finite number is an error; blank lines are ignored. Errors name `source`
// and the line number.
std::vector<std::vector<double>> read_numeric_csv(std::istream& in, size_t columns, const std::string& source);
// Same, from a file path; a directory, an unreadable file and a file without a
// row of numbers (empty, or a header alone) are errors naming it.
std::vector<std::vector<double>> read_numeric_csv_file(const std::string& path, size_t columns);

}  // namespace cdm::experiments
