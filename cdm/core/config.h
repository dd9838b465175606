#pragma once
// Config structs with documented defaults and ranges, loaded from YAML and
// `key=value` overrides, validated once, written back resolved.
//
// A config section is a plain struct deriving from config::Section that lists
// its fields in visit():
//
//   struct SacConfig : config::Section {
//     double tau = 0.005;  // Polyak factor of the target networks
//     void visit(config::Visitor& v) override {
//       v.field("tau", tau, "Polyak factor of the target networks", config::closed(0, 1));
//     }
//   };
//
// Loading, overriding, printing and the documentation table all walk visit().

#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace YAML {
class Node;
}

namespace cdm::config {

// Allowed numeric interval; each end open or closed.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;
  bool contains(double x) const;
  std::string describe() const;  // e.g. "[0, 1)" or "any"
};
inline Range any() { return {}; }
inline Range closed(double lo, double hi) { return {lo, hi, false, false}; }
inline Range open(double lo, double hi) { return {lo, hi, true, true}; }
inline Range open_closed(double lo, double hi) { return {lo, hi, true, false}; }
inline Range closed_open(double lo, double hi) { return {lo, hi, false, true}; }
inline Range at_least(double lo) { return {lo, std::numeric_limits<double>::infinity(), false, true}; }
inline Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, true}; }

class Section;

// Walks the fields of a section. One overload per supported type.
class Visitor {
 public:
  virtual ~Visitor() = default;
  virtual void field(const char* key, bool& value, const char* doc) = 0;
  virtual void field(const char* key, int& value, const char* doc, Range range) = 0;
  virtual void field(const char* key, int64_t& value, const char* doc, Range range) = 0;
  virtual void field(const char* key, double& value, const char* doc, Range range) = 0;
  // A string; when `choices` is non-empty the value must be one of them.
  virtual void field(const char* key, std::string& value, const char* doc,
                     const std::vector<std::string>& choices) = 0;
  virtual void section(const char* key, Section& sub, const char* doc) = 0;
  // A key of this section that was renamed: loading `old_key` is an error naming `new_key` (the
  // full dotted name of its replacement).
  virtual void renamed(const char* old_key, const char* new_key) {}
};

// Base of every config struct.
class Section {
 public:
  virtual ~Section() = default;
  // Lists every field and sub-section.
  virtual void visit(Visitor& v) = 0;
  // Checks relations between fields after loading; throws ConfigError.
  virtual void validate() const {}
};

// Applies a YAML mapping to `root`. `where` names the source for messages.
// Unknown keys, wrong types and out-of-range values throw ConfigError.
void apply_yaml(Section& root, const YAML::Node& node, const std::string& where);
// Loads a YAML file into `root` (fields absent from the file keep their value).
void load_file(Section& root, const std::string& path);
// Applies one `dotted.key=value` override (value parsed as YAML).
void apply_override(Section& root, const std::string& assignment);
// Runs validate() on every section.
void validate_all(Section& root);
// The resolved config as YAML text.
std::string to_yaml(Section& root);
// One Markdown table row per field: key, type, default, range, meaning.
std::string markdown_table(Section& root);
// Every dotted field key, in declaration order.
std::vector<std::string> keys(Section& root);
// Every dotted field key with its value as text (numbers as to_yaml writes them), in declaration order.
std::vector<std::pair<std::string, std::string>> values(Section& root);

}  // namespace cdm::config
