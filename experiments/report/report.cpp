#include "experiments/report/report.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <set>

#include <fmt/format.h>

#include "cdm/core/atomic_file.h"
#include "cdm/core/config.h"
#include "cdm/core/error.h"
#include "experiments/report/plots.h"
#include "experiments/report/scores.h"
#include "experiments/run.h"

namespace fs = std::filesystem;

namespace cdm::experiments::report {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using KeyValues = std::vector<std::pair<std::string, std::string>>;

// Every setting of a run but those that do not change what is learnt: seed, device, threads.
KeyValues setting_values(agents::RunConfig c) {
  KeyValues out;
  for (auto& kv : config::values(c)) {
    if (kv.first == "seed" || kv.first == "device" || kv.first == "threads") continue;
    out.push_back(std::move(kv));
  }
  return out;
}

std::string joined(const KeyValues& kv) {
  std::string s;
  for (const auto& x : kv) s += x.first + "=" + x.second + "\n";
  return s;
}

std::string value_of(const KeyValues& kv, const std::string& key) {
  for (const auto& x : kv) {
    if (x.first == key) return x.second;
  }
  return "";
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

std::string fmt_p(double p) {
  if (!std::isfinite(p)) return "—";
  return p < 0.001 ? fmt::format("{:.1e}", p) : fmt::format("{:.3f}", p);
}

std::string fmt_duration(double s) {
  if (!std::isfinite(s)) return "—";
  if (s < 120) return fmt::format("{:.0f} s", s);
  if (s < 7200) return fmt::format("{:.1f} min", s / 60);
  return fmt::format("{:.2f} h", s / 3600);
}

std::string fmt_steps(double s) {
  if (!std::isfinite(s)) return "—";
  return s >= 10000 ? fmt::format("{:.1f}k", s / 1000) : fmt::format("{:.0f}", s);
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
  Panel ret{"evaluation return (mean ± std over episodes)", "env steps", "return", {}, false};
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
      panels.push_back({c, "env steps", c, {{c, steps, r.metrics.column(c), {}, {}}}, false});
    }
  }
  for (const char* c : {"beta_stab", "energy_ratio"}) {
    if (r.metrics.column_index(c) >= 0) {
      panels.push_back({c, "env steps", c, {{c, steps, r.metrics.column(c), {}, {}}}, false});
    }
  }
  return panels;
}

}  // namespace

Report build_report(const ReportOptions& o) {
  Report rep;
  for (const auto& dir : find_run_dirs(o.runs)) rep.runs.push_back(read_run(dir));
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
    for (auto& g : rep.groups) {
      if (g.env != env) continue;
      g.p_value = (ref != nullptr && &g != ref) ? welch_p_value(finals(g), finals(*ref)) : kNaN;
      std::vector<double> reached;
      for (const auto* r : g.runs) {
        const double s = std::isfinite(es.target) ? steps_to(*r, es.target) : kNaN;
        if (std::isfinite(s)) reached.push_back(s);
      }
      g.reached = static_cast<int>(reached.size());
      g.steps_to_target = reached.empty() ? kNaN : summarize(reached).mean;
    }
    rep.envs.push_back(es);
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
  md += fmt::format("# Report: {} run{} ({} finished), {} group{}\n\n", rep.runs.size(), rep.runs.size() == 1 ? "" : "s",
                    finished, rep.groups.size(), rep.groups.size() == 1 ? "" : "s");
  std::string sources;
  for (const auto& p : o.runs) sources += (sources.empty() ? "`" : ", `") + p + "`";
  md += fmt::format(
      "Made by `cdm report` from the run directories under {} (nothing re-run). A group is the runs "
      "whose configs differ only in the seed; its label is the algorithm and the settings that set it apart from "
      "the algorithm's other groups. Returns are mean evaluation returns of the deterministic policy: *final* is "
      "the last evaluation (the run's final evaluation once it finished), *best* the best evaluation of the run; "
      "mean ± std over seeds with the 95 % confidence interval of the mean (Student's t, n − 1 degrees of "
      "freedom; — where a group has one seed). *p* is Welch's t-test of the final returns against `{}`. *Target* is 90 % of the way from the "
      "random policy's return to the best other method's final mean (the paper's Table 5 measure, stated in "
      "returns so that negative rewards work); *steps to target* is the mean env steps of the first evaluation "
      "at or above it, over the runs that reached it.\n\n",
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
  }

  std::string csv =
      "env,label,algo,runs,finished,steps_min,steps_max,final_mean,final_std,final_ci_low,final_ci_high,best_mean,"
      "best_std,best_ci_low,best_ci_high,p_value,target,reached,steps_to_target,wall_s\n";
  std::vector<std::string> bar_titles;
  std::vector<std::vector<Estimate>> bars;
  for (const auto& es : rep.envs) {
    int d = 1;
    for (const auto& g : rep.groups) {
      if (g.env == es.env && std::isfinite(g.final_return.mean)) d = std::max(d, digits_for(g.final_return.mean));
    }
    md += fmt::format("## {}\n\n", es.env);
    md += fmt::format("| method | runs | env steps | final return | 95 % CI | best return | p vs {} | steps to target | "
                      "wall time / run |\n|---|---|---|---|---|---|---|---|---|\n",
                      o.reference);
    std::vector<Estimate> env_bars;
    std::vector<Series> curves;
    std::vector<Series> beta, ratio;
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
      md += fmt::format("| {} | {} | {} | {} ± {} | [{}, {}] | {} ± {} | {} | {} | {} |\n", g.label, runs, steps,
                        fmt_num(g.final_return.mean, d), spread ? fmt_num(g.final_return.std, d) : "—",
                        spread ? fmt_num(g.final_return.ci_low, d) : "—",
                        spread ? fmt_num(g.final_return.ci_high, d) : "—", fmt_num(g.best_return.mean, d),
                        g.best_return.n > 1 ? fmt_num(g.best_return.std, d) : "—", fmt_p(g.p_value),
                        g.reached > 0 ? fmt::format("{} ({}/{})", fmt_steps(g.steps_to_target), g.reached, g.runs.size())
                                      : fmt::format("— (0/{})", g.runs.size()),
                        fmt_duration(g.wall_s));
      const auto n = [](double x) { return std::isfinite(x) ? fmt::format("{:.9g}", x) : std::string(""); };
      const auto spread_of = [&](const Summary& su, double x) { return su.n > 1 ? n(x) : std::string(""); };
      csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", g.env, g.label, g.algo,
                         g.runs.size(), fin, g.steps_min, g.steps_max, n(g.final_return.mean),
                         spread_of(g.final_return, g.final_return.std), spread_of(g.final_return, g.final_return.ci_low),
                         spread_of(g.final_return, g.final_return.ci_high), n(g.best_return.mean),
                         spread_of(g.best_return, g.best_return.std), spread_of(g.best_return, g.best_return.ci_low),
                         spread_of(g.best_return, g.best_return.ci_high), n(g.p_value),
                         n(es.target), g.reached, n(g.steps_to_target), n(g.wall_s));
      env_bars.push_back({g.label, g.final_return.mean, g.final_return.ci_low, g.final_return.ci_high});
      curves.push_back(mean_curve(g, "eval_return", g.label));
      if (has_column(g, "beta_stab")) beta.push_back(mean_curve(g, "beta_stab", g.label));
      if (has_column(g, "energy_ratio")) ratio.push_back(mean_curve(g, "energy_ratio", g.label));
    }
    md += fmt::format("\nRandom policy: {}. Target: {} (90 % of the way to {}'s final mean).\n\n",
                      fmt_num(es.random, d), fmt_num(es.target, d), es.best_baseline.empty() ? "—" : es.best_baseline);
    bar_titles.push_back(es.env + ": final return (mean, 95 % CI)");
    bars.push_back(env_bars);
    if (o.plots) {
      const auto f = figure("curves-" + es.env);
      draw_lines(f, {{es.env + ": evaluation return (mean over seeds, 95 % CI band)", "env steps", "return", curves,
                      false}});
      rep.figures.push_back(f.path);
      md += fmt::format("![learning curves on {}]({})\n\n", es.env, png_name("curves-" + es.env));
      if (!beta.empty() || !ratio.empty()) {
        const auto s = figure("stability-" + es.env);
        std::vector<Panel> panels;
        if (!beta.empty()) panels.push_back({es.env + ": stability weight beta_stab", "env steps", "beta_stab", beta});
        if (!ratio.empty()) {
          panels.push_back({es.env + ": contraction-energy ratio E_{t+1}/E_t", "env steps", "energy ratio", ratio});
        }
        draw_lines(s, panels, 2);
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
  std::vector<const EnvScores*> scored;
  for (const auto& e : rep.envs) {
    if (e.has_reference) scored.push_back(&e);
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
                      profiles, false}});
      rep.figures.push_back(f.path);
      md += "![performance profiles](profiles.png)\n\n";
    }
  }

  md += "## Runs\n\n| run | status | env steps | final return | best return | wall time |\n|---|---|---|---|---|---|\n";
  for (const auto& r : rep.runs) {
    md += fmt::format("| `{}` | {} | {} | {} | {} | {} |\n", r.dir, r.status, r.env_steps, fmt_num(r.final_return, 2),
                      fmt_num(r.best_return, 2), fmt_duration(r.wall_s));
  }
  rep.markdown = md;
  write_text_atomic((fs::path(o.out_dir) / "report.md").string(), md);
  write_text_atomic((fs::path(o.out_dir) / "groups.csv").string(), csv);
  return rep;
}

}  // namespace cdm::experiments::report
