#include "experiments/report/report.h"

#include <algorithm>
#include <cctype>
#include <tuple>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <set>

#include <fmt/format.h>

#include "cdm/core/atomic_file.h"
#include "cdm/core/config.h"
#include "cdm/core/error.h"
#include "experiments/report/format.h"
#include "experiments/report/measurements.h"
#include "experiments/report/model_noise.h"
#include "experiments/report/wall_time.h"
#include "experiments/report/plots.h"
#include "experiments/report/settings.h"
#include "experiments/report/scores.h"
#include "experiments/run.h"

namespace fs = std::filesystem;

namespace cdm::experiments::report {
namespace {


// The MP4 files under a run's videos/ directory, absolute, ordered by name with the numbers in
// them compared as numbers (rl-video-step-400 before rl-video-step-1200).
std::vector<fs::path> run_videos(const std::string& run_dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  const auto dir = fs::absolute(fs::path(run_dir) / "videos");
  if (!fs::is_directory(dir, ec)) return out;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const auto name = e.path().filename().string();
    const bool partial = name.find(".partial.") != std::string::npos;
    if (e.is_regular_file(ec) && e.path().extension() == ".mp4" && !partial) out.push_back(e.path());
  }
  // (name before its trailing digits, the digits without leading zeros, shorter first): numbers of
  // any length compare as numbers.
  const auto key = [](const fs::path& p) {
    const std::string n = p.stem().string();
    size_t i = n.size();
    while (i > 0 && std::isdigit(static_cast<unsigned char>(n[i - 1]))) --i;
    std::string digits = n.substr(i);
    digits.erase(0, std::min(digits.find_first_not_of('0'), digits.size()));
    return std::make_tuple(n.substr(0, i), digits.size(), digits);
  };
  std::sort(out.begin(), out.end(), [&](const fs::path& a, const fs::path& b) { return key(a) < key(b); });
  return out;
}

std::vector<double> finals(const Group& g) {
  std::vector<double> v;
  for (const auto* r : g.runs) {
    if (std::isfinite(r->final_return)) v.push_back(r->final_return);
  }
  return v;
}

std::vector<double> bests(const Group& g) {
  std::vector<double> v;
  for (const auto* r : g.runs) {
    if (std::isfinite(r->best_return)) v.push_back(r->best_return);
  }
  return v;
}

Summary summary_or_nan(const std::vector<double>& x) {
  if (x.empty()) return Summary{0, kNaN, kNaN, kNaN, kNaN};
  return summarize(x);
}


// Env steps of the first evaluation at or above `target` (NaN: none).
double steps_to(const RunData& r, double target);

// Where the run first reaches `maximum` (within 1e-6), the fraction of its later evaluations at or
// above 97.5 % of it and the deepest drop below it after that; reached = false when it never does.
struct Holding {
  bool reached = false;
  double at = 0.0, held = 0.0, drop = 0.0;
};
Holding holding(const RunData& r, double maximum) {
  const auto steps = r.metrics.column("env_steps");
  const auto ret = r.metrics.column("eval_return");
  Holding h;
  size_t first = ret.size();
  for (size_t i = 0; i < ret.size(); ++i) {
    if (std::isfinite(ret[i]) && ret[i] >= maximum - 1e-6) {
      first = i;
      break;
    }
  }
  if (first == ret.size()) return h;
  h.reached = true;
  h.at = first < steps.size() ? steps[first] : kNaN;
  int later = 0, held = 0;
  for (size_t i = first + 1; i < ret.size(); ++i) {
    if (!std::isfinite(ret[i])) continue;
    ++later;
    held += ret[i] >= 0.975 * maximum ? 1 : 0;
    h.drop = std::max(h.drop, maximum - ret[i]);
  }
  h.held = later > 0 ? static_cast<double>(held) / later : kNaN;  // reached at the last evaluation
  return h;
}

double steps_to(const RunData& r, double target) {
  const auto steps = r.metrics.column("env_steps");
  const auto ret = r.metrics.column("eval_return");
  for (size_t i = 0; i < ret.size() && i < steps.size(); ++i) {
    if (std::isfinite(ret[i]) && ret[i] >= target) return steps[i];
  }
  return kNaN;
}

// Groups the runs by environment and settings and labels them.
std::vector<Group> make_groups(const std::vector<RunData>& runs) {
  std::map<std::pair<std::string, std::string>, Group> by_key;  // (env, settings) -> group
  std::map<std::pair<std::string, std::string>, KeyValues> settings;
  for (const auto& r : runs) {
    const auto kv = setting_values(r.config);
    const auto key = std::make_pair(r.config.env.name, joined(kv));
    auto& g = by_key[key];
    g.env = r.config.env.name;
    g.algo = r.config.algo;
    g.runs.push_back(&r);
    settings[key] = kv;
  }
  // Labels: the algorithm, plus the settings that differ between groups of one algorithm on one
  // environment where a group departs from the algorithm's preset.
  std::map<std::pair<std::string, std::string>, std::vector<std::pair<std::string, std::string>>> family;
  for (const auto& e : by_key) family[{e.second.env, e.second.algo}].push_back(e.first);
  for (const auto& f : family) {
    const auto& keys = f.second;
    std::vector<std::string> differing;
    if (keys.size() > 1) {
      for (const auto& kv : settings[keys.front()]) {
        for (const auto& k : keys) {
          if (value_of(settings[k], kv.first) != kv.second) {
            differing.push_back(kv.first);
            break;
          }
        }
      }
    }
    std::set<std::string> labels;
    bool unique = true;
    const auto label_of = [&](const std::pair<std::string, std::string>& k, bool all) {
      auto& g = by_key[k];
      KeyValues defaults;
      try {
        const std::string preset = g.runs.front()->preset;
        defaults = setting_values(resolve_config({g.algo, g.env, preset, "", {}}));
      } catch (const Error&) {
      }
      std::string label = g.algo;
      for (const auto& d : differing) {
        const auto v = value_of(settings[k], d);
        if (all || v != value_of(defaults, d)) label += " " + d + "=" + v;
      }
      return label;
    };
    for (const auto& k : keys) unique = labels.insert(label_of(k, false)).second && unique;
    for (const auto& k : keys) by_key[k].label = label_of(k, !unique);
  }
  std::vector<Group> groups;
  for (auto& e : by_key) groups.push_back(std::move(e.second));
  std::sort(groups.begin(), groups.end(), [](const Group& a, const Group& b) {
    return a.env != b.env ? a.env < b.env : a.label < b.label;
  });
  return groups;
}

std::string fmt_num(double x, int digits = 1) {
  if (!std::isfinite(x)) return "—";
  return fmt::format("{:.{}f}", x, digits);
}

// Digits for returns of this size: one decimal, two below 10.
int digits_for(double scale) { return std::fabs(scale) < 10 ? 2 : 1; }

std::string fmt_steps(double s) {
  if (!std::isfinite(s)) return "—";
  return s >= 10000 ? fmt::format("{:.1f}k", s / 1000) : fmt::format("{:.0f}", s);
}

// Signed env steps (a difference).
std::string fmt_signed_steps(double s) {
  if (!std::isfinite(s)) return "—";
  return (s < 0 ? "−" : "+") + fmt_steps(std::fabs(s));
}

// The name a figure gives a group: its label when short; for a label of many settings (a grid
// variant that sets several keys), the name its runs' directories share (`cdm sweep` names a run
// <env>-<variant>-s<seed>), else the label cut to 40 characters. A legend entry wider than the
// canvas makes gnuplot leave out the whole key.
std::string figure_name(const Group& g) {
  constexpr size_t kWidth = 40;
  if (g.label.size() <= kWidth) return g.label;
  std::string shared;
  for (const auto* r : g.runs) {
    auto path = fs::path(r->dir).lexically_normal();
    if (path.filename().empty()) path = path.parent_path();
    std::string n = path.filename().string();
    const std::string prefix = g.env + "-", suffix = fmt::format("-s{}", r->config.seed);
    const bool named = n.size() > prefix.size() + suffix.size() && n.rfind(prefix, 0) == 0 &&
                       n.compare(n.size() - suffix.size(), suffix.size(), suffix) == 0;
    n = named ? n.substr(prefix.size(), n.size() - prefix.size() - suffix.size()) : "";
    if (n.empty() || (!shared.empty() && n != shared)) {
      shared.clear();
      break;
    }
    shared = n;
  }
  if (!shared.empty() && shared.size() <= kWidth) return shared;
  return g.label.substr(0, kWidth - 3) + "...";
}

// Mean of `column` over the group's runs, row by row, with the 95 % t-interval where two or more
// runs have the row; x is the rows' mean env steps.
Series mean_curve(const Group& g, const std::string& column, const std::string& title) {
  Series s;
  s.title = title;
  size_t rows = 0;
  for (const auto* r : g.runs) rows = std::max(rows, r->metrics.rows.size());
  for (size_t i = 0; i < rows; ++i) {
    std::vector<double> x, y;
    for (const auto* r : g.runs) {
      const int cs = r->metrics.column_index("env_steps"), cy = r->metrics.column_index(column);
      if (cs < 0 || cy < 0 || i >= r->metrics.rows.size()) continue;
      const double v = r->metrics.rows[i][static_cast<size_t>(cy)];
      if (!std::isfinite(v)) continue;
      x.push_back(r->metrics.rows[i][static_cast<size_t>(cs)]);
      y.push_back(v);
    }
    if (y.empty()) continue;
    const auto sx = summarize(x);
    const auto sy = summarize(y);
    s.x.push_back(sx.mean);
    s.y.push_back(sy.mean);
    s.low.push_back(y.size() > 1 ? sy.ci_low : kNaN);
    s.high.push_back(y.size() > 1 ? sy.ci_high : kNaN);
  }
  return s;
}

bool has_column(const Group& g, const std::string& column) {
  for (const auto* r : g.runs) {
    if (r->metrics.column_index(column) >= 0) return true;
  }
  return false;
}

std::string png_name(const std::string& stem) {
  std::string s;
  for (char c : stem) s += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_') ? c : '_';
  return s + ".png";
}

// The per-run figure: evaluation return with its std band, each loss, β_stab, the energy ratio.
std::vector<Panel> run_panels(const RunData& r) {
  std::vector<Panel> panels;
  const auto steps = r.metrics.column("env_steps");
  Panel ret{"evaluation return (mean ± std over episodes)", "env steps", "return", {}, false, {}};
  Series s;
  s.title = "eval_return";
  s.x = steps;
  s.y = r.metrics.column("eval_return");
  const auto sd = r.metrics.column("eval_return_std");
  for (size_t i = 0; i < s.y.size(); ++i) {
    const double d = i < sd.size() ? sd[i] : kNaN;
    s.low.push_back(s.y[i] - d);
    s.high.push_back(s.y[i] + d);
  }
  ret.series.push_back(s);
  if (r.metrics.column_index("train_return") >= 0) {
    ret.series.push_back({"train_return", steps, r.metrics.column("train_return"), {}, {}});
  }
  panels.push_back(ret);
  for (const auto& c : r.metrics.columns) {
    if (c.size() > 5 && c.compare(c.size() - 5, 5, "_loss") == 0) {
      panels.push_back({c, "env steps", c, {{c, steps, r.metrics.column(c), {}, {}}}, false, {}});
    }
  }
  for (const char* c : {"beta_stab", "energy_ratio"}) {
    if (r.metrics.column_index(c) >= 0) {
      panels.push_back({c, "env steps", c, {{c, steps, r.metrics.column(c), {}, {}}}, false, {}});
    }
  }
  return panels;
}

}  // namespace

std::map<uint64_t, double> finals_by_seed(const Group& g) {
  std::map<uint64_t, double> out;
  for (const auto* r : g.runs) {
    if (std::isfinite(r->final_return)) out[r->config.seed] = r->final_return;
  }
  return out;
}

Report build_report(const ReportOptions& o) {
  Report rep;
  // A run of a sweep still starting (no metrics.csv, its header not yet written, no evaluation row)
  // is left out and counted, so a report made while a sweep writes never fails on it.
  for (const auto& dir : find_run_dirs(o.runs)) {
    auto r = read_run(dir);
    if (r.metrics.rows.empty()) {
      rep.skipped.push_back(dir);
    } else {
      rep.runs.push_back(std::move(r));
    }
  }
  if (rep.runs.empty()) {
    throw InputError(fmt::format("no run under {} has a first evaluation yet ({} started)",
                                 o.runs.size() == 1 ? "'" + o.runs[0] + "'" : std::string("the given paths"),
                                 rep.skipped.size()));
  }
  rep.groups = make_groups(rep.runs);

  std::vector<std::string> env_names;
  for (const auto& g : rep.groups) {
    if (env_names.empty() || env_names.back() != g.env) env_names.push_back(g.env);
  }
  for (auto& g : rep.groups) {
    g.final_return = summary_or_nan(finals(g));
    g.best_return = summary_or_nan(bests(g));
    double wall = 0.0;
    g.steps_min = std::numeric_limits<int64_t>::max();
    g.steps_max = 0;
    for (const auto* r : g.runs) {
      wall += r->wall_s;
      g.steps_min = std::min(g.steps_min, r->env_steps);
      g.steps_max = std::max(g.steps_max, r->env_steps);
    }
    g.wall_s = wall / static_cast<double>(g.runs.size());
  }
  for (const auto& env : env_names) {
    EnvScores es;
    es.env = env;
    const Group* ref = nullptr;
    const Group* best = nullptr;
    const Group* best_any = nullptr;
    for (const auto& g : rep.groups) {
      if (g.env != env) continue;
      if (g.label == o.reference) ref = &g;
      const bool finite = std::isfinite(g.final_return.mean);
      if (finite && (best_any == nullptr || g.final_return.mean > best_any->final_return.mean)) best_any = &g;
      if (finite && g.label != o.reference && (best == nullptr || g.final_return.mean > best->final_return.mean)) {
        best = &g;
      }
    }
    if (best == nullptr) best = best_any;
    es.random = kNaN;
    for (const auto& g : rep.groups) {
      if (g.env != env) continue;
      try {
        es.random = random_policy_return(g.runs.front()->config.env, o.random_episodes);
      } catch (const Error&) {
        // An environment this program does not have (a user's own): no random score, no target.
      }
      break;
    }
    if (const auto refscore = reference_score(env); refscore && std::isfinite(es.random)) {
      es.has_reference = true;
      es.reference = refscore->value;
      es.reference_source = refscore->source;
    }
    es.best_baseline = best ? best->label : "";
    es.target = best ? es.random + 0.9 * (best->final_return.mean - es.random) : kNaN;
    std::optional<double> maximum;
    for (const auto& g : rep.groups) {
      if (g.env == env) {
        maximum = maximum_return(g.runs.front()->config.env);
        break;
      }
    }
    for (auto& g : rep.groups) {
      if (g.env != env) continue;
      const bool compared = ref != nullptr && &g != ref;
      g.p_value = compared ? welch_p_value(finals(g), finals(*ref)) : kNaN;
      g.paired_p = g.detectable = kNaN;
      g.difference = Summary{0, kNaN, kNaN, kNaN, kNaN};
      g.pairs = 0;
      if (compared) {
        const auto c = compare_by_seed(finals_by_seed(g), finals_by_seed(*ref));
        g.pairs = c.pairs;
        if (c.pairs > 0) {
          g.difference = c.difference;
          g.paired_p = c.p;
          g.detectable = c.detectable;
        }
      }
      std::vector<double> reached;
      std::map<uint64_t, double> reached_by_seed;
      for (const auto* r : g.runs) {
        const double s = std::isfinite(es.target) ? steps_to(*r, es.target) : kNaN;
        if (std::isfinite(s)) {
          reached.push_back(s);
          reached_by_seed[r->config.seed] = s;
        }
      }
      g.reached = static_cast<int>(reached.size());
      g.steps_to_target = reached.empty() ? kNaN : summarize(reached).mean;
      g.steps_difference = Summary{0, kNaN, kNaN, kNaN, kNaN};
      if (compared) {
        std::vector<double> d;
        for (const auto* r : ref->runs) {
          const auto it = reached_by_seed.find(r->config.seed);
          const double s = std::isfinite(es.target) ? steps_to(*r, es.target) : kNaN;
          if (it != reached_by_seed.end() && std::isfinite(s)) d.push_back(s - it->second);
        }
        if (!d.empty()) g.steps_difference = summarize(d);
      }
      g.reached_max = 0;
      g.held_fraction = g.deepest_drop = kNaN;
      if (maximum) {
        // Means over the runs with evaluations after they reached it.
        double held = 0.0, drop = 0.0;
        int later = 0;
        for (const auto* r : g.runs) {
          const auto h = holding(*r, *maximum);
          if (!h.reached) continue;
          ++g.reached_max;
          if (!std::isfinite(h.held)) continue;
          ++later;
          held += h.held;
          drop += h.drop;
        }
        if (later > 0) {
          g.held_fraction = held / later;
          g.deepest_drop = drop / later;
        }
      }
    }
    rep.envs.push_back(es);
  }
  // Holm–Bonferroni over every comparison against the reference in this report, for each test.
  std::vector<double> welch, paired;
  for (const auto& g : rep.groups) {
    welch.push_back(g.p_value);
    paired.push_back(g.paired_p);
  }
  const auto welch_holm = holm_adjust(welch), paired_holm = holm_adjust(paired);
  for (size_t i = 0; i < rep.groups.size(); ++i) {
    rep.groups[i].p_holm = welch_holm[i];
    rep.groups[i].paired_p_holm = paired_holm[i];
  }
  return rep;
}

namespace {

// Normalised final scores of `label` per environment with a reference (outer: environments).
std::vector<std::vector<double>> scores_of(const Report& rep, const std::string& label,
                                           const std::vector<const EnvScores*>& envs) {
  std::vector<std::vector<double>> out;
  for (const auto* e : envs) {
    std::vector<double> task;
    for (const auto& g : rep.groups) {
      if (g.env != e->env || g.label != label) continue;
      for (double f : finals(g)) task.push_back(normalized_score(f, e->random, e->reference));
    }
    out.push_back(task);
  }
  return out;
}

// The environment options of the report's first run on `env`.
envs::EnvOptions env_options_of(const Report& rep, const std::string& env) {
  for (const auto& g : rep.groups) {
    if (g.env == env) return g.runs.front()->config.env;
  }
  return {};
}

std::string interval_text(const Interval& i, int digits = 2) {
  return fmt::format("{} [{}, {}]", fmt_num(i.point, digits), fmt_num(i.low, digits), fmt_num(i.high, digits));
}

}  // namespace

Report write_report(const ReportOptions& o) {
  if (o.out_dir.empty()) throw ConfigError("cdm report needs --out DIR");
  Report rep = build_report(o);
  fs::create_directories(o.out_dir);
  const auto figure = [&](const std::string& stem) {
    Figure f;
    f.path = (fs::path(o.out_dir) / png_name(stem)).string();
    f.gnuplot = o.gnuplot;
    return f;
  };
  std::string md;
  size_t finished = 0;
  for (const auto& r : rep.runs) finished += r.finished() ? 1 : 0;
  md += fmt::format("# Report: {} run{} ({} finished), {} group{}{}\n\n", rep.runs.size(), rep.runs.size() == 1 ? "" : "s",
                    finished, rep.groups.size(), rep.groups.size() == 1 ? "" : "s",
                    rep.skipped.empty() ? std::string()
                                        : fmt::format("; {} run{} without a first evaluation left out", rep.skipped.size(),
                                                      rep.skipped.size() == 1 ? "" : "s"));
  std::string sources;
  for (const auto& p : o.runs) sources += (sources.empty() ? "`" : ", `") + p + "`";
  md += fmt::format(
      "Made by `cdm report` from the run directories under {} (nothing re-run). A group is the runs "
      "whose configs differ only in the seed; its label is the algorithm and the settings that set it apart from "
      "the algorithm's other groups. Returns are mean evaluation returns of the deterministic policy: *final* is "
      "the last evaluation (the run's final evaluation once it finished), *best* the best evaluation of the run; "
      "mean ± std over seeds with the 95 % confidence interval of the mean (Student's t, n − 1 degrees of "
      "freedom; — where a group has one seed). *Δ final* is the method's final return minus `{}`'s over the "
      "seeds both ran (runs of one seed share their evaluation start states), with its 95 % t-interval; *paired "
      "p* is the paired t-test of those differences, *Welch p* Welch's unequal-variance t-test of the two groups' "
      "final returns, each with its Holm–Bonferroni-adjusted value over every comparison of this report in "
      "brackets (a difference is called only where the adjusted p < 0.05); *detectable Δ* is the difference the "
      "paired test would detect with 80 % power at α = 0.05 given the differences' spread. *Target* is 90 % of "
      "the way from the "
      "random policy's return to the best other method's final mean (the paper's Table 5 measure, stated in "
      "returns so that negative rewards work); *steps to target* is the mean env steps of the first evaluation "
      "at or above it, over the runs that reached it, and *Δ steps* the reference's steps to the target minus the "
      "method's on the seeds where both reached it, with its 95 % t-interval (negative: the reference got there "
      "sooner).\n\n",
      sources, o.reference);

  if (rep.runs.size() == 1) {
    const auto& r = rep.runs.front();
    md += fmt::format("| run | algorithm | environment | status | env steps | final return | best return | wall time |\n"
                      "|---|---|---|---|---|---|---|---|\n| `{}` | {} | {} | {} | {} | {} | {} | {} |\n\n",
                      r.dir, r.config.algo, r.config.env.name, r.status, r.env_steps, fmt_num(r.final_return, 2),
                      fmt_num(r.best_return, 2), fmt_duration(r.wall_s));
    if (o.plots && !r.metrics.rows.empty()) {
      const auto f = figure("run");
      draw_lines(f, run_panels(r), 2);
      rep.figures.push_back(f.path);
      md += "![the run's curves](run.png)\n\n";
    }
    const auto videos = run_videos(r.dir);
    if (!videos.empty()) {
      md += "Videos of the run (`cdm render`, `eval.video_every`):\n\n";
      for (const auto& v : videos) {
        std::error_code ec;
        auto link = fs::relative(v, fs::absolute(o.out_dir), ec);
        if (ec || link.empty()) link = fs::absolute(v);
        md += fmt::format("- [{}]({})\n", v.filename().string(), link.generic_string());
      }
      md += "\n";
    }
  }

  std::string csv =
      "env,label,algo,runs,finished,steps_min,steps_max,final_mean,final_std,final_ci_low,final_ci_high,best_mean,"
      "best_std,best_ci_low,best_ci_high,p_value,p_holm,pairs,difference_mean,difference_ci_low,difference_ci_high,"
      "paired_p,paired_p_holm,detectable,target,reached,steps_to_target,steps_difference_mean,"
      "steps_difference_ci_low,steps_difference_ci_high,steps_difference_pairs,reached_max,held_fraction,deepest_drop,"
      "wall_s\n";
  std::vector<std::string> bar_titles;
  std::vector<std::vector<Estimate>> bars;
  // A method keeps its colour in every figure: the order of first appearance.
  std::vector<std::string> palette;
  for (const auto& g : rep.groups) {
    if (std::find(palette.begin(), palette.end(), g.label) == palette.end()) palette.push_back(g.label);
  }
  const auto colour_of = [&](const std::string& label) {
    return static_cast<int>(std::find(palette.begin(), palette.end(), label) - palette.begin());
  };
  // The reference and its variants (`cdm ...`): drawn in every panel, on top. Figures name a group
  // by figure_name(); this map leads back to its label.
  std::map<std::string, std::string> label_of_figure_name;
  const auto label_of = [&](const std::string& name) -> const std::string& {
    const auto it = label_of_figure_name.find(name);
    return it == label_of_figure_name.end() ? name : it->second;
  };
  const auto featured = [&](const std::string& name) {
    const std::string& label = label_of(name);
    return label == o.reference || label.rfind(o.reference + " ", 0) == 0;
  };
  // Series in panels of at most five: the featured ones in every panel, on top, the others the
  // rest of five at a time. Where the featured ones alone fill a panel and others are left (a grid
  // of the reference's variants), only the reference itself is repeated and its variants take
  // turns, four at a time.
  const auto small_multiples = [&](const std::vector<Series>& series) {
    std::vector<Series> top, rest;
    for (const auto& c : series) (featured(c.title) ? top : rest).push_back(c);
    if (top.size() > 5 || (top.size() == 5 && !rest.empty())) {
      std::vector<Series> reference, variants;
      for (const auto& t : top) (label_of(t.title) == o.reference ? reference : variants).push_back(t);
      rest.insert(rest.begin(), variants.begin(), variants.end());
      top = reference;
    }
    std::vector<std::vector<Series>> chunks;
    const size_t per = top.size() >= 5 ? 1 : 5 - top.size();
    for (size_t i = 0; i < std::max<size_t>(rest.size(), 1); i += per) {
      std::vector<Series> chunk(rest.begin() + static_cast<std::ptrdiff_t>(std::min(rest.size(), i)),
                                rest.begin() + static_cast<std::ptrdiff_t>(std::min(rest.size(), i + per)));
      chunk.insert(chunk.end(), top.begin(), top.end());
      chunks.push_back(chunk);
    }
    return chunks;
  };
  std::string measurements_csv, model_noise_csv;
  int stale = 0;
  for (const auto& r : rep.runs) stale += r.stale_measurements;
  for (const auto& es : rep.envs) {
    int d = 1;
    for (const auto& g : rep.groups) {
      if (g.env == es.env && std::isfinite(g.final_return.mean)) d = std::max(d, digits_for(g.final_return.mean));
    }
    md += fmt::format("## {}\n\n", es.env);
    md += fmt::format(
        "| method | runs | env steps | final return | 95 % CI | best return | Δ final vs {} (paired) [95 % CI] | "
        "paired p (Holm) | Welch p (Holm) | detectable Δ | steps to target | Δ steps ({} − method) [95 % CI] | "
        "wall time / run |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
        o.reference, o.reference);
    std::vector<Estimate> env_bars;
    std::vector<Series> curves;
    std::vector<Series> beta, ratio;
    double alpha = kNaN;
    for (const auto& g : rep.groups) {
      if (g.env != es.env) continue;
      size_t fin = 0;
      for (const auto* r : g.runs) fin += r->finished() ? 1 : 0;
      const std::string runs =
          fin == g.runs.size() ? std::to_string(g.runs.size()) : fmt::format("{} ({} running)", g.runs.size(),
                                                                             g.runs.size() - fin);
      const std::string steps =
          g.steps_min == g.steps_max ? fmt_steps(static_cast<double>(g.steps_max))
                                     : fmt_steps(static_cast<double>(g.steps_min)) + "–" +
                                           fmt_steps(static_cast<double>(g.steps_max));
      // One seed has no spread and no interval: they are shown as "—", not as 0.
      const bool spread = g.final_return.n > 1;
      const std::string diff =
          g.pairs == 0 ? "—"
                       : g.pairs == 1 ? fmt::format("{} (1 seed)", fmt_num(g.difference.mean, d))
                                      : fmt::format("{} [{}, {}] ({} seeds)", fmt_num(g.difference.mean, d),
                                                    fmt_num(g.difference.ci_low, d), fmt_num(g.difference.ci_high, d),
                                                    g.pairs);
      const std::string sdiff =
          g.steps_difference.n == 0
              ? "—"
              : g.steps_difference.n == 1
                    ? fmt::format("{} (1 seed)", fmt_steps(g.steps_difference.mean))
                    : fmt::format("{} [{}, {}] ({} seeds)", fmt_signed_steps(g.steps_difference.mean),
                                  fmt_signed_steps(g.steps_difference.ci_low),
                                  fmt_signed_steps(g.steps_difference.ci_high), g.steps_difference.n);
      const auto with_holm = [](double p, double holm) {
        return std::isfinite(p) ? fmt::format("{} ({})", fmt_p(p), fmt_p(holm)) : std::string("—");
      };
      md += fmt::format("| {} | {} | {} | {} ± {} | [{}, {}] | {} ± {} | {} | {} | {} | {} | {} | {} | {} |\n", g.label,
                        runs, steps, fmt_num(g.final_return.mean, d), spread ? fmt_num(g.final_return.std, d) : "—",
                        spread ? fmt_num(g.final_return.ci_low, d) : "—",
                        spread ? fmt_num(g.final_return.ci_high, d) : "—", fmt_num(g.best_return.mean, d),
                        g.best_return.n > 1 ? fmt_num(g.best_return.std, d) : "—", diff,
                        with_holm(g.paired_p, g.paired_p_holm), with_holm(g.p_value, g.p_holm),
                        fmt_num(g.detectable, d),
                        g.reached > 0 ? fmt::format("{} ({}/{})", fmt_steps(g.steps_to_target), g.reached, g.runs.size())
                                      : fmt::format("— (0/{})", g.runs.size()),
                        sdiff, fmt_duration(g.wall_s));
      const auto n = [](double x) { return std::isfinite(x) ? fmt::format("{:.9g}", x) : std::string(""); };
      const auto spread_of = [&](const Summary& su, double x) { return su.n > 1 ? n(x) : std::string(""); };
      csv += fmt::format(
          "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
          g.env, g.label, g.algo, g.runs.size(), fin, g.steps_min, g.steps_max, n(g.final_return.mean),
          spread_of(g.final_return, g.final_return.std), spread_of(g.final_return, g.final_return.ci_low),
          spread_of(g.final_return, g.final_return.ci_high), n(g.best_return.mean),
          spread_of(g.best_return, g.best_return.std), spread_of(g.best_return, g.best_return.ci_low),
          spread_of(g.best_return, g.best_return.ci_high), n(g.p_value), n(g.p_holm), g.pairs, n(g.difference.mean),
          spread_of(g.difference, g.difference.ci_low), spread_of(g.difference, g.difference.ci_high), n(g.paired_p),
          n(g.paired_p_holm), n(g.detectable), n(es.target), g.reached, n(g.steps_to_target),
          n(g.steps_difference.mean), spread_of(g.steps_difference, g.steps_difference.ci_low),
          spread_of(g.steps_difference, g.steps_difference.ci_high), g.steps_difference.n, g.reached_max,
          n(g.held_fraction), n(g.deepest_drop), n(g.wall_s));
      const std::string name = figure_name(g);
      label_of_figure_name[name] = g.label;
      env_bars.push_back({name, g.final_return.mean, g.final_return.ci_low, g.final_return.ci_high});
      auto curve = mean_curve(g, "eval_return", name);
      curve.colour = colour_of(g.label);
      curves.push_back(curve);
      if (has_column(g, "beta_stab")) {
        beta.push_back(mean_curve(g, "beta_stab", name));
        beta.back().colour = colour_of(g.label);
      }
      if (has_column(g, "energy_ratio")) {
        ratio.push_back(mean_curve(g, "energy_ratio", name));
        ratio.back().colour = colour_of(g.label);
        const auto a = value_of(setting_values(g.runs.front()->config), "contraction.alpha");
        if (!a.empty()) alpha = std::stod(a);
      }
    }
    md += fmt::format("\nRandom policy: {}. Target: {} (90 % of the way to {}'s final mean).\n\n",
                      fmt_num(es.random, d), fmt_num(es.target, d), es.best_baseline.empty() ? "—" : es.best_baseline);
    // Learning stability where the environment has a maximum return.
    const auto maximum = maximum_return(env_options_of(rep, es.env));
    if (maximum) {
      md += fmt::format(
          "Holding the maximum ({}): per run, the env steps of the first evaluation at {}, the fraction of the "
          "evaluations after it at or above {} (97.5 %), and the deepest drop below {} after it (— where it was "
          "reached at the last evaluation; such runs are left out of the means).\n\n"
          "| method | seed | reached at | held | deepest drop |\n|---|---|---|---|---|\n",
          fmt_num(*maximum, 0), fmt_num(*maximum, 0), fmt_num(0.975 * *maximum, 1), fmt_num(*maximum, 0));
      for (const auto& g : rep.groups) {
        if (g.env != es.env) continue;
        for (const auto* r : g.runs) {
          const auto h = holding(*r, *maximum);
          md += fmt::format("| {} | {} | {} | {} | {} |\n", g.label, r->config.seed, h.reached ? fmt_steps(h.at) : "never",
                            h.reached && std::isfinite(h.held) ? fmt::format("{:.2f}", h.held) : "—",
                            h.reached && std::isfinite(h.held) ? fmt_num(h.drop, 1) : "—");
        }
      }
      // The held fraction against the reference's, paired by seed over the seeds where both runs
      // reached the maximum before their last evaluation; Holm over this table's comparisons.
      const Group* held_ref = nullptr;
      for (const auto& g : rep.groups) {
        if (g.env == es.env && g.label == o.reference) held_ref = &g;
      }
      const auto held_by_seed = [&](const Group& g) {
        std::map<uint64_t, double> out;
        for (const auto* r : g.runs) {
          const auto h = holding(*r, *maximum);
          if (h.reached && std::isfinite(h.held)) out[r->config.seed] = h.held;
        }
        return out;
      };
      std::vector<SeedComparison> held_cmp;
      std::vector<double> held_p;
      for (const auto& g : rep.groups) {
        if (g.env != es.env) continue;
        const auto c = held_ref && &g != held_ref ? compare_by_seed(held_by_seed(g), held_by_seed(*held_ref))
                                                  : SeedComparison{};
        held_cmp.push_back(c);
        held_p.push_back(c.p);
      }
      const auto held_holm = holm_adjust(held_p);
      md += fmt::format(
          "\n| method | runs that reached it | mean held fraction | Δ held vs {} (paired) [95 % CI] | paired p (Holm) | "
          "detectable Δ | mean deepest drop |\n|---|---|---|---|---|---|---|\n",
          o.reference);
      size_t k = 0;
      for (const auto& g : rep.groups) {
        if (g.env != es.env) continue;
        const auto& c = held_cmp[k];
        const std::string diff =
            c.difference.n == 0   ? "—"
            : c.difference.n == 1 ? fmt::format("{:+.2f} (1 seed)", c.difference.mean)
                                  : fmt::format("{:+.2f} [{:+.2f}, {:+.2f}] ({} seeds)", c.difference.mean,
                                                c.difference.ci_low, c.difference.ci_high, c.difference.n);
        md += fmt::format("| {} | {}/{} | {} | {} | {} | {} | {} |\n", g.label, g.reached_max, g.runs.size(),
                          std::isfinite(g.held_fraction) ? fmt::format("{:.2f}", g.held_fraction) : "—", diff,
                          std::isfinite(c.p) ? fmt::format("{} ({})", fmt_p(c.p), fmt_p(held_holm[k])) : "—",
                          std::isfinite(c.detectable) ? fmt::format("{:.2f}", c.detectable) : "—",
                          fmt_num(g.deepest_drop, 1));
        ++k;
      }
      md += fmt::format(
          "\nΔ held: the method's held fraction minus {}'s on the seeds where both reached the maximum before their "
          "last evaluation; paired t-test, Holm–Bonferroni over this table's comparisons; detectable Δ: the difference "
          "the paired test would find with 80 % power at α = 0.05.\n\n",
          o.reference);
    }
    if (const auto m = model_noise_table(rep.groups, es.env, es.random, o.reference, figure_name);
        !m.markdown.empty()) {
      md += fmt::format("### Model noise on {}\n\n", es.env) + m.markdown;
      model_noise_csv += m.csv_rows;
    }
    if (const auto m = measurements_table(rep.groups, es.env, o.reference, figure_name); !m.markdown.empty()) {
      md += fmt::format("### Certificates and recorded evaluations on {}\n\n", es.env) + m.markdown;
      measurements_csv += m.csv_rows;
    }
    bar_titles.push_back(es.env + ": final return (mean, 95 % CI)");
    bars.push_back(env_bars);
    if (o.plots) {
      // Small multiples of at most five methods (small_multiples above).
      std::vector<Guide> guides;
      if (std::isfinite(es.random)) guides.push_back({fmt::format("random policy ({})", fmt_num(es.random, d)), es.random});
      int64_t budget = 0;
      for (const auto& g : rep.groups) {
        if (g.env == es.env) budget = std::max(budget, g.steps_max);
      }
      for (const auto& p : published_points(es.env)) {
        // A published value only at the budget reached here: a line across the panel compares the
        // runs' final returns with it, and one from an earlier budget would compare them with
        // another point of the published curve.
        if (p.env_steps != budget) continue;
        guides.push_back({fmt::format("{} published at {} steps: {}", p.algo, fmt_steps(static_cast<double>(p.env_steps)),
                                      fmt_num(p.value, d)),
                          p.value});
      }
      std::vector<Panel> panels;
      for (auto& chunk : small_multiples(curves)) {
        panels.push_back({es.env + ": evaluation return (mean over seeds, 95 % CI band)", "env steps", "return",
                          std::move(chunk), false, guides});
      }
      const auto f = figure("curves-" + es.env);
      draw_lines(f, panels, std::min<int>(2, static_cast<int>(panels.size())));
      rep.figures.push_back(f.path);
      md += fmt::format("![learning curves on {}]({})\n\n", es.env, png_name("curves-" + es.env));
      if (!beta.empty() || !ratio.empty()) {
        const auto s = figure("stability-" + es.env);
        // A row per small multiple: beta_stab beside the energy ratio.
        std::vector<Panel> panels2;
        const auto beta_chunks = beta.empty() ? std::vector<std::vector<Series>>{} : small_multiples(beta);
        const auto ratio_chunks = ratio.empty() ? std::vector<std::vector<Series>>{} : small_multiples(ratio);
        for (size_t i = 0; i < std::max(beta_chunks.size(), ratio_chunks.size()); ++i) {
          if (i < beta_chunks.size()) {
            panels2.push_back({es.env + ": stability weight beta_stab", "env steps", "beta_stab", beta_chunks[i], false, {}});
          }
          if (i < ratio_chunks.size()) {
            // A log axis: the ratios of one grid span orders of magnitude (an open-loop variant's
            // hundreds beside a closed loop's ones), and 1 and alpha^2 stay readable beside them.
            Panel r{es.env + ": contraction-energy ratio E_{t+1}/E_t (log scale)", "env steps", "energy ratio",
                    ratio_chunks[i], true, {}};
            if (std::isfinite(alpha)) r.guides.push_back({fmt::format("alpha^2 = {:.4g}", alpha * alpha), alpha * alpha});
            panels2.push_back(r);
          }
        }
        draw_lines(s, panels2, beta_chunks.empty() || ratio_chunks.empty() ? std::min<int>(2, static_cast<int>(panels2.size())) : 2);
        rep.figures.push_back(s.path);
        md += fmt::format("![stability on {}]({})\n\n", es.env, png_name("stability-" + es.env));
      }
    }
  }
  if (o.plots && rep.runs.size() > 1) {
    const auto f = figure("final-returns");
    draw_estimates(f, bar_titles, "final return", bars, std::min<int>(3, static_cast<int>(bar_titles.size())));
    rep.figures.push_back(f.path);
    md += "![final returns per method and environment](final-returns.png)\n\n";
  }

  // rliable's aggregates over the environments with a reference score, for the methods run on all
  // of them.
  // Environments where every method ends at the maximum return tell no method apart: they stay out.
  std::vector<const EnvScores*> scored;
  std::vector<std::string> at_ceiling;
  for (const auto& e : rep.envs) {
    if (!e.has_reference) continue;
    const auto maximum = maximum_return(env_options_of(rep, e.env));
    bool all_at_max = maximum.has_value();
    for (const auto& g : rep.groups) {
      if (g.env == e.env && maximum) all_at_max = all_at_max && g.final_return.mean >= 0.975 * *maximum;
    }
    if (all_at_max) {
      at_ceiling.push_back(e.env);
    } else {
      scored.push_back(&e);
    }
  }
  std::vector<std::string> labels;
  for (const auto& g : rep.groups) {
    if (std::find(labels.begin(), labels.end(), g.label) == labels.end()) labels.push_back(g.label);
  }
  std::vector<std::string> common, partial;
  for (const auto& l : labels) {
    bool everywhere = !scored.empty();
    for (const auto* e : scored) {
      bool found = false;
      for (const auto& g : rep.groups) found = found || (g.env == e->env && g.label == l && !finals(g).empty());
      everywhere = everywhere && found;
    }
    (everywhere ? common : partial).push_back(l);
  }
  if (!common.empty()) {
    md += "## Normalised scores\n\n";
    md += "Score = (final return − random) / (reference − random) per environment: 0 is the uniformly random "
          "policy's mean return (" + std::to_string(o.random_episodes) +
          " episodes from a fixed seed), 1 the reference. The aggregates follow rliable (Agarwal et al. 2021): "
          "interquartile mean (IQM) and mean with 95 % stratified-bootstrap intervals (" +
          std::to_string(o.bootstrap_reps) +
          " resamples of the seeds within each environment), the probability that `" + o.reference +
          "` scores higher than the method on a random environment (Mann–Whitney, bootstrap interval), and the "
          "run-score distribution (performance profile: the fraction of runs scoring above τ).\n\n";
    if (!at_ceiling.empty()) {
      std::string c;
      for (const auto& e : at_ceiling) c += (c.empty() ? "" : ", ") + e;
      md += fmt::format("Left out: {} (every method's final mean within 2.5 % of the maximum return).\n\n", c);
    }
    md += "| environment | random | reference | reference source |\n|---|---|---|---|\n";
    for (const auto* e : scored) {
      md += fmt::format("| {} | {} | {} | {} |\n", e->env, fmt_num(e->random, 2), fmt_num(e->reference, 2),
                        e->reference_source);
    }
    const bool has_ref = std::find(common.begin(), common.end(), o.reference) != common.end();
    md += fmt::format("\n| method | IQM [95 % CI] | mean [95 % CI] | P({} > method) [95 % CI] | τ=0.25 | τ=0.5 | "
                      "τ=0.75 | τ=1 |\n|---|---|---|---|---|---|---|---|\n",
                      o.reference);
    const std::vector<double> taus_table{0.25, 0.5, 0.75, 1.0};
    double lo = 0.0, hi = 1.25;
    for (const auto& l : common) {
      for (const auto& t : scores_of(rep, l, scored)) {
        for (double x : t) {
          lo = std::min(lo, x);
          hi = std::max(hi, x);
        }
      }
    }
    const auto taus = linspace(lo - 0.05 * (hi - lo), hi, 201);  // from below every score
    std::vector<Series> profiles;
    const auto mean_of_tasks = [](const std::vector<std::vector<double>>& s) {
      double sum = 0.0;
      for (const auto& t : s) sum += summarize(t).mean;
      return sum / static_cast<double>(s.size());
    };
    for (const auto& l : common) {
      const auto s = scores_of(rep, l, scored);
      const auto iqm = stratified_bootstrap(s, iqm_of_tasks, o.bootstrap_reps, o.seed);
      const auto mean = stratified_bootstrap(s, mean_of_tasks, o.bootstrap_reps, o.seed);
      std::string poi = "—";
      if (has_ref && l != o.reference) {
        poi = interval_text(
            probability_of_improvement_interval(scores_of(rep, o.reference, scored), s, o.bootstrap_reps, o.seed));
      }
      const auto at = performance_profile(s, taus_table);
      md += fmt::format("| {} | {} | {} | {} | {:.2f} | {:.2f} | {:.2f} | {:.2f} |\n", l, interval_text(iqm),
                        interval_text(mean), poi, at[0], at[1], at[2], at[3]);
      profiles.push_back({l, taus, performance_profile(s, taus), {}, {}});
    }
    if (!partial.empty()) {
      std::string p;
      for (const auto& l : partial) p += (p.empty() ? "`" : "`, `") + l;
      md += fmt::format("\nLeft out of the aggregates (not run on every environment with a reference): {}`.\n", p);
    }
    md += "\n";
    if (o.plots) {
      const auto f = figure("profiles");
      draw_lines(f, {{"performance profiles (fraction of runs with normalised score > tau)", "tau", "fraction of runs",
                      profiles, false, {}}});
      rep.figures.push_back(f.path);
      md += "![performance profiles](profiles.png)\n\n";
    }
  }

  std::string wall_time_csv;
  if (o.wall_time_steps > 0) {
    const auto w = wall_time_table(rep.groups, o.wall_time_steps, o.reference, figure_name);
    if (!w.markdown.empty()) {
      md += fmt::format("## Wall time at {} env steps\n\n", fmt_steps(static_cast<double>(o.wall_time_steps))) +
            w.markdown;
      wall_time_csv = w.csv_rows;
    }
  }

  // Where the runs came from.
  std::map<std::string, int> builds;
  for (const auto& r : rep.runs) {
    const std::string key =
        fmt::format("commit {}, {} build, GEMM {}, BLAS kernel {}, CPU {} (vector path {})",
                    r.commit.empty() ? "not recorded" : "`" + r.commit + "`", r.build_type.empty() ? "?" : r.build_type,
                    r.gemm.empty() ? "?" : r.gemm, r.blas_kernel.empty() ? "?" : r.blas_kernel,
                    r.cpu.empty() ? "?" : r.cpu, r.vector_path.empty() ? "?" : r.vector_path);
    ++builds[key];
  }
  md += "## Provenance\n\n| runs | built from and run on |\n|---|---|\n";
  for (const auto& [k, count] : builds) md += fmt::format("| {} | {} |\n", count, k);
  md += "\n";

  if (stale > 0) {
    md += fmt::format(
        "{} measurement{} of another checkpoint than {} run's last evaluation (a certificate.json or an "
        "evaluations.json entry made before the run trained on) {} left out.\n\n",
        stale, stale == 1 ? "" : "s", stale == 1 ? "its" : "a", stale == 1 ? "is" : "are");
  }
  md += "## Runs\n\n| run | status | env steps | final return | best return | wall time |\n|---|---|---|---|---|---|\n";
  for (const auto& r : rep.runs) {
    md += fmt::format("| `{}` | {} | {} | {} | {} | {} |\n", r.dir, r.status, r.env_steps, fmt_num(r.final_return, 2),
                      fmt_num(r.best_return, 2), fmt_duration(r.wall_s));
  }
  rep.markdown = md;
  write_text_atomic((fs::path(o.out_dir) / "report.md").string(), md);
  write_text_atomic((fs::path(o.out_dir) / "groups.csv").string(), csv);
  if (!model_noise_csv.empty()) {
    write_text_atomic((fs::path(o.out_dir) / "model_noise.csv").string(), kModelNoiseCsvHeader + model_noise_csv);
  }
  if (!wall_time_csv.empty()) {
    write_text_atomic((fs::path(o.out_dir) / "wall_time.csv").string(), kWallTimeCsvHeader + wall_time_csv);
  }
  if (!measurements_csv.empty()) {
    write_text_atomic((fs::path(o.out_dir) / "measurements.csv").string(), kMeasurementsCsvHeader + measurements_csv);
  }
  return rep;
}

}  // namespace cdm::experiments::report
