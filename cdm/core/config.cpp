#include "cdm/core/config.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "cdm/core/error.h"

namespace cdm::config {

bool Range::contains(double x) const {
  if (std::isnan(x)) return false;
  if (lo_open ? !(x > lo) : !(x >= lo)) return false;
  if (hi_open ? !(x < hi) : !(x <= hi)) return false;
  return true;
}

namespace {

std::string num(double x) {
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  return fmt::format("{}", x);
}

std::string join(const std::vector<std::string>& v, const char* sep = ", ") {
  std::string out;
  for (size_t i = 0; i < v.size(); ++i) out += (i ? sep : "") + v[i];
  return out;
}

std::string dotted(const std::string& prefix, const char* key) {
  return prefix.empty() ? std::string(key) : prefix + "." + key;
}

std::string describe_node(const YAML::Node& n) {
  if (n.IsScalar()) return n.Scalar();
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

// Collects the key names of one section (not recursive).
class KeyLister : public Visitor {
 public:
  std::vector<std::string> names;
  void field(const char* k, bool&, const char*) override { names.push_back(k); }
  void field(const char* k, int&, const char*, Range) override { names.push_back(k); }
  void field(const char* k, int64_t&, const char*, Range) override { names.push_back(k); }
  void field(const char* k, double&, const char*, Range) override { names.push_back(k); }
  void field(const char* k, std::string&, const char*, const std::vector<std::string>&) override {
    names.push_back(k);
  }
  void section(const char* k, Section&, const char*) override { names.push_back(k); }
  void renamed(const char* old_key, const char* new_key) override { renames.emplace_back(old_key, new_key); }
  std::vector<std::pair<std::string, std::string>> renames;
};

// Writes YAML values into a section, checking keys, types and ranges.
class Loader : public Visitor {
 public:
  Loader(const YAML::Node& node, std::string prefix, std::string where)
      : node_(node), prefix_(std::move(prefix)), where_(std::move(where)) {}

  void field(const char* k, bool& v, const char*) override {
    const YAML::Node n = node_[k];
    if (!n) return;
    if (!n.IsScalar()) fail_type(k, n, "a boolean (true/false)");
    try {
      v = n.as<bool>();
    } catch (const YAML::Exception&) {
      fail_type(k, n, "a boolean (true/false)");
    }
  }
  void field(const char* k, int& v, const char* doc, Range r) override {
    int64_t x = v;
    field(k, x, doc, r);
    if (x < std::numeric_limits<int>::min() || x > std::numeric_limits<int>::max()) {
      throw ConfigError(fmt::format("{}: config key '{}': value {} does not fit a 32-bit integer", where_,
                                    dotted(prefix_, k), x));
    }
    v = static_cast<int>(x);
  }
  void field(const char* k, int64_t& v, const char*, Range r) override {
    const YAML::Node n = node_[k];
    if (!n) return;
    int64_t x = 0;
    if (!n.IsScalar()) fail_type(k, n, "an integer");
    try {
      x = n.as<int64_t>();
    } catch (const YAML::Exception&) {
      // Accept integral floats written like 1e5.
      double d = 0;
      try {
        d = n.as<double>();
      } catch (const YAML::Exception&) {
        fail_type(k, n, "an integer");
      }
      if (std::floor(d) != d || std::fabs(d) > 9.0e15) fail_type(k, n, "an integer");
      x = static_cast<int64_t>(d);
    }
    check_range(k, n, static_cast<double>(x), r);
    v = x;
  }
  void field(const char* k, double& v, const char*, Range r) override {
    const YAML::Node n = node_[k];
    if (!n) return;
    if (!n.IsScalar()) fail_type(k, n, "a number");
    double x = 0;
    try {
      x = n.as<double>();
    } catch (const YAML::Exception&) {
      fail_type(k, n, "a number");
    }
    check_range(k, n, x, r);
    v = x;
  }
  void field(const char* k, std::string& v, const char*, const std::vector<std::string>& choices) override {
    const YAML::Node n = node_[k];
    if (!n) return;
    if (!n.IsScalar()) fail_type(k, n, "a string");
    const std::string s = n.Scalar();
    if (!choices.empty() && std::find(choices.begin(), choices.end(), s) == choices.end()) {
      throw ConfigError(fmt::format("{}: config key '{}': value '{}' is not one of: {}", where_,
                                    dotted(prefix_, k), s, join(choices)));
    }
    v = s;
  }
  void section(const char* k, Section& sub, const char*) override {
    const YAML::Node n = node_[k];
    if (!n || n.IsNull()) return;
    if (!n.IsMap()) {
      throw ConfigError(fmt::format("{}: config key '{}' is a section and needs a mapping, got '{}'", where_,
                                    dotted(prefix_, k), describe_node(n)));
    }
    apply(sub, n, dotted(prefix_, k), where_);
  }

  static void apply(Section& s, const YAML::Node& node, const std::string& prefix, const std::string& where) {
    if (!node.IsMap()) {
      throw ConfigError(fmt::format("{}: expected a mapping of config keys{}", where,
                                    prefix.empty() ? "" : " in section '" + prefix + "'"));
    }
    KeyLister lister;
    s.visit(lister);
    std::vector<std::pair<std::string, int>> seen;  // key, line
    for (const auto& kv : node) {
      const int line = kv.first.Mark().line + 1;
      if (!kv.first.IsScalar()) {
        throw ConfigError(fmt::format("{}: line {}: a config key must be a name{}, got '{}'", where, line,
                                      prefix.empty() ? "" : " in section '" + prefix + "'", describe_node(kv.first)));
      }
      const std::string key = kv.first.Scalar();
      for (const auto& [other, other_line] : seen) {
        if (other == key) {
          throw ConfigError(fmt::format("{}: config key '{}' appears twice, on lines {} and {}", where,
                                        dotted(prefix, key.c_str()), other_line, line));
        }
      }
      seen.emplace_back(key, line);
      if (std::find(lister.names.begin(), lister.names.end(), key) == lister.names.end()) {
        for (const auto& [old_key, new_key] : lister.renames) {
          if (key == old_key) {
            throw ConfigError(fmt::format("{}: config key '{}' was renamed: use '{}'", where,
                                          dotted(prefix, key.c_str()), new_key));
          }
        }
        throw ConfigError(fmt::format("{}: unknown config key '{}'; valid keys of {}: {}", where,
                                      dotted(prefix, key.c_str()),
                                      prefix.empty() ? std::string("the top level") : "section '" + prefix + "'",
                                      join(lister.names)));
      }
    }
    Loader loader(node, prefix, where);
    s.visit(loader);
  }

 private:
  [[noreturn]] void fail_type(const char* k, const YAML::Node& n, const char* want) const {
    throw ConfigError(fmt::format("{}: config key '{}': value '{}' is not {}", where_, dotted(prefix_, k),
                                  describe_node(n), want));
  }
  void check_range(const char* k, const YAML::Node& n, double x, const Range& r) const {
    if (!r.contains(x)) {
      throw ConfigError(fmt::format("{}: config key '{}': value {} is out of range {}", where_, dotted(prefix_, k),
                                    describe_node(n), r.describe()));
    }
  }

  const YAML::Node& node_;
  std::string prefix_;
  std::string where_;
};

class Validator : public Visitor {
 public:
  void field(const char*, bool&, const char*) override {}
  void field(const char*, int&, const char*, Range) override {}
  void field(const char*, int64_t&, const char*, Range) override {}
  void field(const char*, double&, const char*, Range) override {}
  void field(const char*, std::string&, const char*, const std::vector<std::string>&) override {}
  void section(const char*, Section& sub, const char*) override { validate_all(sub); }
};

class Emitter : public Visitor {
 public:
  explicit Emitter(YAML::Emitter& e) : e_(e) {}
  void field(const char* k, bool& v, const char*) override { e_ << YAML::Key << k << YAML::Value << v; }
  void field(const char* k, int& v, const char*, Range) override { e_ << YAML::Key << k << YAML::Value << v; }
  void field(const char* k, int64_t& v, const char*, Range) override {
    e_ << YAML::Key << k << YAML::Value << v;
  }
  void field(const char* k, double& v, const char*, Range) override {
    e_ << YAML::Key << k << YAML::Value << fmt::format("{}", v);
  }
  void field(const char* k, std::string& v, const char*, const std::vector<std::string>&) override {
    e_ << YAML::Key << k << YAML::Value << YAML::DoubleQuoted << v;
  }
  void section(const char* k, Section& sub, const char*) override {
    e_ << YAML::Key << k << YAML::Value << YAML::BeginMap;
    sub.visit(*this);
    e_ << YAML::EndMap;
  }

 private:
  YAML::Emitter& e_;
};

std::string md_escape(std::string s) {
  std::string out;
  for (char c : s) out += (c == '|') ? std::string("\\|") : std::string(1, c);
  return out;
}

class TableWriter : public Visitor {
 public:
  explicit TableWriter(std::string prefix, std::ostringstream& out) : prefix_(std::move(prefix)), out_(out) {}
  void field(const char* k, bool& v, const char* doc) override { row(k, "bool", v ? "true" : "false", "true, false", doc); }
  void field(const char* k, int& v, const char* doc, Range r) override {
    row(k, "int", std::to_string(v), r.describe(), doc);
  }
  void field(const char* k, int64_t& v, const char* doc, Range r) override {
    row(k, "int", std::to_string(v), r.describe(), doc);
  }
  void field(const char* k, double& v, const char* doc, Range r) override {
    row(k, "float", fmt::format("{}", v), r.describe(), doc);
  }
  void field(const char* k, std::string& v, const char* doc, const std::vector<std::string>& c) override {
    row(k, "string", v.empty() ? "\"\"" : v, c.empty() ? "any" : join(c, ", "), doc);
  }
  void section(const char* k, Section& sub, const char*) override {
    TableWriter w(dotted(prefix_, k), out_);
    sub.visit(w);
  }

 private:
  void row(const char* k, const char* type, const std::string& def, const std::string& range, const char* doc) {
    out_ << "| `" << dotted(prefix_, k) << "` | " << type << " | " << md_escape(def) << " | " << md_escape(range)
         << " | " << md_escape(doc) << " |\n";
  }
  std::string prefix_;
  std::ostringstream& out_;
};

class ValueCollector : public Visitor {
 public:
  using Out = std::vector<std::pair<std::string, std::string>>;
  explicit ValueCollector(std::string prefix, Out& out) : prefix_(std::move(prefix)), out_(out) {}
  void field(const char* k, bool& v, const char*) override { add(k, v ? "true" : "false"); }
  void field(const char* k, int& v, const char*, Range) override { add(k, std::to_string(v)); }
  void field(const char* k, int64_t& v, const char*, Range) override { add(k, std::to_string(v)); }
  void field(const char* k, double& v, const char*, Range) override { add(k, fmt::format("{}", v)); }
  void field(const char* k, std::string& v, const char*, const std::vector<std::string>&) override { add(k, v); }
  void section(const char* k, Section& sub, const char*) override {
    ValueCollector c(dotted(prefix_, k), out_);
    sub.visit(c);
  }

 private:
  void add(const char* k, std::string value) { out_.emplace_back(dotted(prefix_, k), std::move(value)); }
  std::string prefix_;
  Out& out_;
};

}  // namespace

std::string Range::describe() const {
  const bool lo_inf = std::isinf(lo), hi_inf = std::isinf(hi);
  if (lo_inf && hi_inf) return "any";
  if (hi_inf) return fmt::format("{} {}", lo_open ? ">" : ">=", num(lo));
  if (lo_inf) return fmt::format("{} {}", hi_open ? "<" : "<=", num(hi));
  return fmt::format("{}{}, {}{}", lo_open ? "(" : "[", num(lo), num(hi), hi_open ? ")" : "]");
}

void apply_yaml(Section& root, const YAML::Node& node, const std::string& where) {
  if (!node || node.IsNull()) return;
  Loader::apply(root, node, "", where);
}

void load_file(Section& root, const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(fmt::format("config file '{}' cannot be opened", path));
  YAML::Node node;
  try {
    node = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw ConfigError(fmt::format("config file '{}': YAML syntax error: {}", path, e.what()));
  }
  apply_yaml(root, node, path);
}

void apply_override(Section& root, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ConfigError(fmt::format("override '{}': expected key=value (e.g. contraction.alpha=0.9)", assignment));
  }
  const std::string key = assignment.substr(0, eq);
  const std::string value = assignment.substr(eq + 1);
  YAML::Node leaf;
  try {
    leaf = YAML::Load(value);
  } catch (const YAML::Exception& e) {
    throw ConfigError(fmt::format("override '{}': value cannot be parsed: {}", assignment, e.what()));
  }
  if (value.empty()) leaf = YAML::Node(std::string());
  // Build {a: {b: {c: value}}} and apply it like a file.
  std::vector<std::string> parts;
  std::stringstream ss(key);
  for (std::string p; std::getline(ss, p, '.');) {
    if (p.empty()) throw ConfigError(fmt::format("override '{}': empty component in key '{}'", assignment, key));
    parts.push_back(p);
  }
  YAML::Node node = leaf;
  for (auto it = parts.rbegin(); it != parts.rend(); ++it) {
    YAML::Node parent(YAML::NodeType::Map);
    parent[*it] = node;
    node = parent;
  }
  apply_yaml(root, node, fmt::format("--set {}", assignment));
}

void validate_all(Section& root) {
  root.validate();
  Validator v;
  root.visit(v);
}

std::string to_yaml(Section& root) {
  YAML::Emitter e;
  e << YAML::BeginMap;
  Emitter em(e);
  root.visit(em);
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

std::string markdown_table(Section& root) {
  std::ostringstream out;
  out << "| key | type | default | range | meaning |\n|---|---|---|---|---|\n";
  TableWriter w("", out);
  root.visit(w);
  return out.str();
}

std::vector<std::pair<std::string, std::string>> values(Section& root) {
  std::vector<std::pair<std::string, std::string>> out;
  ValueCollector c("", out);
  root.visit(c);
  return out;
}

std::vector<std::string> keys(Section& root) {
  std::vector<std::string> out;
  for (auto& [key, value] : values(root)) out.push_back(key);
  return out;
}

}  // namespace cdm::config
