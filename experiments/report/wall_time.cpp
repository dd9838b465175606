#include "experiments/report/wall_time.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include <fmt/format.h>

#include "experiments/report/format.h"
#include "experiments/report/statistics.h"

namespace cdm::experiments::report {
namespace {

struct Cell {
  const Group* group = nullptr;
  size_t runs = 0;                // runs with a wall time
  double wall_s = NAN;            // mean over them
  bool extrapolated = false;      // any of them
  double rate_s = NAN;            // mean seconds per env step over their last kWallRateWindow steps
  std::vector<std::string> notes;  // the extrapolated runs: where they stopped, at what rate
};

std::string ratio_text(double r) { return std::isfinite(r) ? fmt::format("{:.3g}", r) : "—"; }

}  // namespace

WallProjection project_wall_time(const RunData& run, int64_t steps) {
  WallProjection p;
  const auto s = run.metrics.column("env_steps");
  const auto w = run.metrics.column("wall_s");
  std::vector<std::pair<double, double>> rows;  // (env steps, wall s), steps > 0
  for (size_t i = 0; i < std::min(s.size(), w.size()); ++i) {
    if (std::isfinite(s[i]) && s[i] > 0 && std::isfinite(w[i])) rows.emplace_back(s[i], w[i]);
  }
  if (rows.empty() || steps <= 0) return p;
  const auto& last = rows.back();
  size_t from = 0;  // the last row at least kWallRateWindow steps before the last one (else the first)
  for (size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].first <= last.first - static_cast<double>(kWallRateWindow)) from = i;
  }
  if (rows[from].first < last.first) p.rate_s = (last.second - rows[from].second) / (last.first - rows[from].first);
  const double n = static_cast<double>(steps);
  if (n > last.first) {
    p.extrapolated = true;
    if (std::isfinite(p.rate_s)) p.wall_s = last.second + p.rate_s * (n - last.first);
    return p;
  }
  size_t i = 0;
  while (rows[i].first < n) ++i;
  if (i == 0) {
    p.wall_s = rows[0].second * n / rows[0].first;
  } else {
    const auto& a = rows[i - 1];
    const auto& b = rows[i];
    p.wall_s = a.second + (b.second - a.second) * (n - a.first) / (b.first - a.first);
  }
  return p;
}

WallTimeTable wall_time_table(const std::vector<Group>& groups, int64_t steps, const std::string& reference,
                              const std::function<std::string(const Group&)>& name) {
  WallTimeTable out;
  std::vector<std::string> envs, labels;
  std::map<std::pair<std::string, std::string>, Cell> cells;  // (env, label)
  for (const auto& g : groups) {
    Cell c;
    c.group = &g;
    double sum = 0.0, rate = 0.0;
    size_t rates = 0;
    for (const auto* r : g.runs) {
      const auto p = project_wall_time(*r, steps);
      if (!std::isfinite(p.wall_s)) continue;
      ++c.runs;
      sum += p.wall_s;
      if (std::isfinite(p.rate_s)) {
        rate += p.rate_s;
        ++rates;
      }
      if (p.extrapolated) {
        c.extrapolated = true;
        c.notes.push_back(fmt::format("seed {} stopped at {} env steps, {:.3g} s per env step over its last {}",
                                      r->config.seed, r->env_steps, p.rate_s, kWallRateWindow));
      }
    }
    if (c.runs == 0) continue;
    c.wall_s = sum / static_cast<double>(c.runs);
    c.rate_s = rates > 0 ? rate / static_cast<double>(rates) : NAN;
    if (std::find(envs.begin(), envs.end(), g.env) == envs.end()) envs.push_back(g.env);
    if (std::find(labels.begin(), labels.end(), g.label) == labels.end()) labels.push_back(g.label);
    out.csv_rows += fmt::format("{},\"{}\",{},{},{},{},{}\n", g.env, name(g), c.runs, c.extrapolated ? 1 : 0, steps,
                                csv_number(c.wall_s), csv_number(c.rate_s));
    cells[{g.env, g.label}] = std::move(c);
  }
  if (cells.empty()) return out;
  const auto cell = [&](const std::string& env, const std::string& label) -> const Cell* {
    const auto it = cells.find({env, label});
    return it == cells.end() ? nullptr : &it->second;
  };
  const auto label_name = [&](const std::string& label) {
    for (const auto& [key, c] : cells) {
      if (key.second == label) return name(*c.group);
    }
    return label;
  };

  std::string& md = out.markdown;
  md += fmt::format(
      "Wall time of a run at {} env steps, from its metrics rows (mean over its seeds). * extrapolated: the run "
      "stopped earlier and goes on at the rate of its last {} env steps, a lower bound where a step's cost grows "
      "with the data. Time compares only between runs of one machine under one load.\n\n| method |",
      steps, kWallRateWindow);
  for (const auto& e : envs) md += fmt::format(" {} |", e);
  md += "\n|---|";
  for (size_t i = 0; i < envs.size(); ++i) md += "---|";
  md += "\n";
  for (const auto& l : labels) {
    md += fmt::format("| {} |", label_name(l));
    for (const auto& e : envs) {
      const auto* c = cell(e, l);
      md += c ? fmt::format(" {}{} |", fmt_duration(c->wall_s), c->extrapolated ? " *" : "") : " — |";
    }
    md += "\n";
  }
  std::vector<std::string> notes;
  for (const auto& l : labels) {
    for (const auto& e : envs) {
      if (const auto* c = cell(e, l)) {
        for (const auto& n : c->notes) notes.push_back(fmt::format("{} on {}: {}", label_name(l), e, n));
      }
    }
  }
  if (!notes.empty()) {
    md += "\n";
    for (const auto& n : notes) md += "- " + n + "\n";
  }

  // The reference's wall time over each other method's, on the environments where both ran.
  bool has_reference = false;
  for (const auto& e : envs) has_reference = has_reference || cell(e, reference) != nullptr;
  if (!has_reference || labels.size() < 2) {
    md += "\n";
    return out;
  }
  struct RatioRow {
    std::string label;
    std::vector<double> log_ratio;
    Summary summary{0, NAN, NAN, NAN, NAN};
    double p = NAN;
  };
  std::vector<RatioRow> rows;
  std::vector<double> ps;
  for (const auto& l : labels) {
    if (l == reference) continue;
    RatioRow row{l, {}};
    std::vector<double> zeros;
    for (const auto& e : envs) {
      const auto* a = cell(e, reference);
      const auto* b = cell(e, l);
      if (a && b && a->wall_s > 0 && b->wall_s > 0) row.log_ratio.push_back(std::log(a->wall_s / b->wall_s));
    }
    if (!row.log_ratio.empty()) row.summary = summarize(row.log_ratio);
    zeros.assign(row.log_ratio.size(), 0.0);
    if (row.log_ratio.size() > 1) row.p = paired_t_p_value(row.log_ratio, zeros);
    ps.push_back(row.p);
    rows.push_back(std::move(row));
  }
  const auto holm = holm_adjust(ps);
  const std::string ref_name = label_name(reference);
  md += fmt::format("\n| {} ÷ method |", ref_name);
  for (const auto& e : envs) md += fmt::format(" {} |", e);
  md += " geometric mean [95 % CI] over environments | p (ratio = 1), Holm |\n|---|";
  for (size_t i = 0; i < envs.size() + 2; ++i) md += "---|";
  md += "\n";
  for (size_t k = 0; k < rows.size(); ++k) {
    const auto& row = rows[k];
    md += fmt::format("| {} ÷ {} |", ref_name, label_name(row.label));
    for (const auto& e : envs) {
      const auto* a = cell(e, reference);
      const auto* b = cell(e, row.label);
      md += a && b ? fmt::format(" {}{} |", ratio_text(a->wall_s / b->wall_s),
                                 a->extrapolated || b->extrapolated ? " *" : "")
                   : " — |";
    }
    const auto& s = row.summary;
    md += s.n == 0   ? " — |"
          : s.n == 1 ? fmt::format(" {} (1 environment) |", ratio_text(std::exp(s.mean)))
                     : fmt::format(" {} [{}, {}] ({} environments) |", ratio_text(std::exp(s.mean)),
                                   ratio_text(std::exp(s.ci_low)), ratio_text(std::exp(s.ci_high)), s.n);
    md += std::isfinite(row.p) ? fmt::format(" {} ({}) |\n", fmt_p(row.p), fmt_p(holm[k])) : " — |\n";
  }
  md += fmt::format(
      "\nRatios above 1: {} takes longer. The interval and the test are Student's t over the environments of the "
      "log ratios; Holm–Bonferroni over this table's comparisons.\n\n",
      ref_name);
  return out;
}

}  // namespace cdm::experiments::report
