#include "experiments/sweep/grid.h"

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "cdm/core/config.h"
#include "cdm/core/error.h"
#include "experiments/run.h"

namespace cdm::experiments::sweep {
namespace {

using Settings = std::vector<std::pair<std::string, std::string>>;

void put(Settings& s, const std::string& key, const std::string& value) {
  for (auto& kv : s) {
    if (kv.first == key) {
      kv.second = value;
      return;
    }
  }
  s.emplace_back(key, value);
}

std::string get(const Settings& s, const std::string& key) {
  for (const auto& kv : s) {
    if (kv.first == key) return kv.second;
  }
  return "";
}

int line_of(const YAML::Node& n) { return n.Mark().line + 1; }

[[noreturn]] void fail(const std::string& source, const YAML::Node& n, const std::string& what) {
  throw ConfigError(fmt::format("{}:{}: {}", source, line_of(n), what));
}

std::string scalar(const std::string& source, const YAML::Node& n, const std::string& what) {
  if (!n.IsScalar()) fail(source, n, fmt::format("{} must be a single value", what));
  return n.Scalar();
}

// A mapping of key -> scalar value, in file order.
Settings settings_of(const std::string& source, const YAML::Node& n, const std::string& what) {
  Settings s;
  if (!n || n.IsNull()) return s;
  if (!n.IsMap()) fail(source, n, fmt::format("{} must be a mapping of config keys to values", what));
  for (const auto& kv : n) {
    const std::string key = scalar(source, kv.first, fmt::format("a key of {}", what));
    put(s, key, scalar(source, kv.second, fmt::format("{}'s value of '{}'", what, key)));
  }
  return s;
}

struct Axis {
  std::string key;
  std::vector<std::string> values;
};

std::vector<Axis> axes_of(const std::string& source, const YAML::Node& n) {
  std::vector<Axis> axes;
  if (!n || n.IsNull()) return axes;
  if (!n.IsMap()) fail(source, n, "axes must be a mapping from a config key to its list of values");
  for (const auto& kv : n) {
    Axis a;
    a.key = scalar(source, kv.first, "an axis key");
    if (!kv.second.IsSequence() || kv.second.size() == 0) {
      fail(source, kv.second, fmt::format("axis '{}' must be a non-empty list of values", a.key));
    }
    for (const auto& v : kv.second) a.values.push_back(scalar(source, v, fmt::format("a value of axis '{}'", a.key)));
    axes.push_back(std::move(a));
  }
  return axes;
}

struct Variant {
  std::string name;
  Settings settings;
};

std::vector<Variant> variants_of(const std::string& source, const YAML::Node& n) {
  std::vector<Variant> vs;
  if (!n || n.IsNull()) return vs;
  if (!n.IsMap()) fail(source, n, "variants must be a mapping from a name to a mapping of settings");
  for (const auto& kv : n) {
    Variant v;
    v.name = scalar(source, kv.first, "a variant name");
    if (v.name.empty() || v.name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_.") !=
                              std::string::npos) {
      fail(source, kv.first, fmt::format("variant name '{}' may hold only letters, digits, '_' and '.'", v.name));
    }
    v.settings = settings_of(source, kv.second, fmt::format("variant '{}'", v.name));
    vs.push_back(std::move(v));
  }
  return vs;
}

struct Rule {
  Settings match, set;
};

std::vector<Rule> rules_of(const std::string& source, const YAML::Node& n) {
  std::vector<Rule> rules;
  if (!n || n.IsNull()) return rules;
  if (!n.IsSequence()) fail(source, n, "when must be a list of {match: ..., set: ...} rules");
  for (const auto& r : n) {
    if (!r.IsMap()) fail(source, r, "a rule of when must be a mapping with keys match and set");
    for (const auto& kv : r) {
      const auto k = scalar(source, kv.first, "a key of a rule");
      if (k != "match" && k != "set") fail(source, kv.first, fmt::format("unknown key '{}' in a rule (match, set)", k));
    }
    if (!r["set"]) fail(source, r, "a rule of when needs `set`");
    rules.push_back({settings_of(source, r["match"], "a rule's match"), settings_of(source, r["set"], "a rule's set")});
  }
  return rules;
}

void check_keys(const std::string& source, const YAML::Node& n, const std::set<std::string>& allowed,
                const std::string& what) {
  if (!n.IsMap()) fail(source, n, fmt::format("{} must be a mapping", what));
  for (const auto& kv : n) {
    const auto k = scalar(source, kv.first, fmt::format("a key of {}", what));
    if (allowed.count(k) == 0) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      fail(source, kv.first, fmt::format("unknown key '{}' in {} (known: {})", k, what, list));
    }
  }
}

// Characters of a run name: anything else becomes '_'.
std::string name_part(const std::string& s) {
  std::string out;
  for (char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
                    c == '_' || c == '=';
    out += ok ? c : '_';
  }
  return out;
}

bool is_special(const std::string& key) { return key == "algo" || key == "preset" || key == "env.name"; }

}  // namespace

std::string GridRun::setting(const std::string& key) const { return get(settings, key); }

std::vector<std::string> GridRun::train_args(const std::string& dir) const {
  std::vector<std::string> a{"train", "--algo", config.algo, "--env", config.env.name};
  if (!preset.empty()) a.insert(a.end(), {"--preset", preset});
  a.insert(a.end(), {"--seed", std::to_string(config.seed), "--steps", std::to_string(config.steps)});
  for (const auto& kv : settings) {
    if (is_special(kv.first) || kv.first == "seed" || kv.first == "steps") continue;
    a.push_back("--set");
    a.push_back(kv.first + "=" + kv.second);
  }
  a.insert(a.end(), {"--out", dir, "--resume"});
  return a;
}

Grid parse_grid(const std::string& yaml_text, const std::string& source, const std::string& scale) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(fmt::format("{}:{}: not valid YAML: {}", source, e.mark.line + 1, e.msg));
  }
  if (!root.IsMap()) throw ConfigError(fmt::format("{}: a grid file is a mapping (base, axes, variants, ...)", source));
  check_keys(source, root, {"description", "base", "axes", "variants", "when", "scales"}, "the grid");
  Grid g;
  g.source = source;
  g.scale = scale;
  if (root["description"]) g.description = scalar(source, root["description"], "description");
  Settings base = settings_of(source, root["base"], "base");
  std::vector<Axis> axes = axes_of(source, root["axes"]);
  std::vector<Variant> variants = variants_of(source, root["variants"]);
  std::vector<Rule> rules = rules_of(source, root["when"]);

  if (!scale.empty()) {
    const auto scales = root["scales"];
    if (!scales || !scales.IsMap() || !scales[scale]) {
      std::string names;
      if (scales && scales.IsMap()) {
        for (const auto& kv : scales) names += (names.empty() ? "" : ", ") + kv.first.Scalar();
      }
      throw ConfigError(fmt::format("{}: no scale '{}' (scales: {})", source, scale, names.empty() ? "none" : names));
    }
    const auto s = scales[scale];
    check_keys(source, s, {"base", "axes", "variants", "when"}, fmt::format("scale '{}'", scale));
    for (const auto& kv : settings_of(source, s["base"], fmt::format("scale '{}' base", scale))) {
      put(base, kv.first, kv.second);
    }
    for (auto& a : axes_of(source, s["axes"])) {
      bool replaced = false;
      for (auto& old : axes) {
        if (old.key == a.key) {
          old.values = a.values;
          replaced = true;
        }
      }
      if (!replaced) axes.push_back(std::move(a));
    }
    if (s["variants"]) variants = variants_of(source, s["variants"]);
    for (auto& r : rules_of(source, s["when"])) rules.push_back(std::move(r));
  }
  if (variants.empty()) variants.push_back({"", {}});

  // The product: the first axis varies slowest, the variants fastest within one setting of the axes.
  std::vector<size_t> index(axes.size(), 0);
  std::set<std::string> names;
  for (bool more = true; more;) {
    for (const auto& v : variants) {
      GridRun run;
      run.variant = v.name;
      run.settings = base;
      for (size_t i = 0; i < axes.size(); ++i) put(run.settings, axes[i].key, axes[i].values[index[i]]);
      for (const auto& kv : v.settings) put(run.settings, kv.first, kv.second);
      for (const auto& r : rules) {
        bool match = true;
        for (const auto& kv : r.match) match = match && get(run.settings, kv.first) == kv.second;
        if (!match) continue;
        for (const auto& kv : r.set) put(run.settings, kv.first, kv.second);
      }
      run.preset = get(run.settings, "preset");
      ConfigRequest req;
      req.algo = get(run.settings, "algo");
      req.env = get(run.settings, "env.name");
      req.preset = run.preset;
      for (const auto& kv : run.settings) {
        if (!is_special(kv.first)) req.sets.push_back(kv.first + "=" + kv.second);
      }
      try {
        run.config = resolve_config(req);
        config::validate_all(run.config);
      } catch (const Error& e) {
        std::string where;
        for (const auto& kv : run.settings) where += fmt::format("{}{}={}", where.empty() ? "" : " ", kv.first, kv.second);
        throw ConfigError(fmt::format("{}: the run {{{}}}: {}", source, where, e.what()));
      }
      std::vector<std::string> parts{run.config.env.name, v.name.empty() ? run.config.algo : v.name};
      for (const auto& a : axes) {
        if (a.key == "env.name" || a.key == "seed" || a.key == "algo") continue;
        parts.push_back(a.key + "=" + get(run.settings, a.key));
      }
      parts.push_back("s" + std::to_string(run.config.seed));
      for (const auto& p : parts) run.name += (run.name.empty() ? "" : "-") + name_part(p);
      if (!names.insert(run.name).second) {
        throw ConfigError(fmt::format("{}: two runs are both named '{}': give the variants or axes values that tell "
                                      "them apart",
                                      source, run.name));
      }
      g.runs.push_back(std::move(run));
    }
    // Next index of the product (odometer, last axis fastest).
    more = false;
    for (size_t i = axes.size(); i-- > 0;) {
      if (++index[i] < axes[i].values.size()) {
        more = true;
        break;
      }
      index[i] = 0;
    }
  }
  return g;
}

Grid load_grid(const std::string& path, const std::string& scale) {
  std::ifstream in(path);
  if (!in || std::filesystem::is_directory(path)) throw InputError(fmt::format("cannot read grid file '{}'", path));
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_grid(ss.str(), path, scale);
}

}  // namespace cdm::experiments::sweep
