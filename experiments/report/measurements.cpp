#include "experiments/report/measurements.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <fmt/format.h>

#include "experiments/report/format.h"

namespace cdm::experiments::report {
namespace {

using Scale = Measurement::Scale;

struct Row {
  std::string measurement;
  Scale scale = Scale::kPlain;
  const Group* group = nullptr;
  std::map<uint64_t, double> by_seed;  // the value compared: log for ratios
  Summary summary;                     // of by_seed's values
  SeedComparison against;              // against the reference (pairs = 0: none)
  double holm = NAN;
};

// A value or a difference in the table's units: % and points for fractions; for ratios, compared as
// logs, the ratio and the factor.
double shown(Scale s, double x) { return s == Scale::kRatio ? std::exp(x) : s == Scale::kFraction ? 100 * x : x; }

std::string number(Scale s, double x) {
  if (!std::isfinite(x)) return "—";
  x = shown(s, x);
  if (s == Scale::kFraction) return fmt::format("{:.1f} %", x);
  const double a = std::fabs(x);
  if (a != 0 && (a < 0.01 || a >= 1e5)) return fmt::format("{:.3g}", x);
  return a < 10 ? fmt::format("{:.3g}", x) : fmt::format("{:.1f}", x);
}

// A difference: points for fractions, a factor for ratios, signed otherwise.
std::string difference(Scale s, double x) {
  if (!std::isfinite(x)) return "—";
  if (s == Scale::kRatio) return fmt::format("×{:.3g}", std::exp(x));
  if (s == Scale::kFraction) return fmt::format("{:+.1f}", 100 * x);
  return std::fabs(x) < 10 ? fmt::format("{:+.3g}", x) : fmt::format("{:+.1f}", x);
}



}  // namespace

MeasurementsTable measurements_table(const std::vector<Group>& groups, const std::string& env,
                                     const std::string& reference,
                                     const std::function<std::string(const Group&)>& name) {
  // Measurements in the order the runs first have them.
  std::vector<std::pair<std::string, Scale>> kinds;
  for (const auto& g : groups) {
    if (g.env != env) continue;
    for (const auto* r : g.runs) {
      for (const auto& m : r->measurements) {
        bool known = false;
        for (const auto& k : kinds) known = known || k.first == m.name;
        if (!known) kinds.emplace_back(m.name, m.scale);
      }
    }
  }
  MeasurementsTable out;
  if (kinds.empty()) return out;
  const Group* ref = nullptr;
  for (const auto& g : groups) {
    if (g.env == env && g.label == reference) ref = &g;
  }
  const auto values = [](const Group& g, const std::string& measurement, Scale scale) {
    std::map<uint64_t, double> v;
    for (const auto* r : g.runs) {
      for (const auto& m : r->measurements) {
        if (m.name != measurement) continue;
        if (scale == Scale::kRatio && !(m.value > 0)) continue;  // no log of a non-positive ratio
        v[r->config.seed] = scale == Scale::kRatio ? std::log(m.value) : m.value;
      }
    }
    return v;
  };
  std::vector<Row> rows;
  for (const auto& [measurement, scale] : kinds) {
    const auto ref_values = ref ? values(*ref, measurement, scale) : std::map<uint64_t, double>{};
    for (const auto& g : groups) {
      if (g.env != env) continue;
      Row row{measurement, scale, &g, values(g, measurement, scale), {}, {}, NAN};
      if (row.by_seed.empty()) continue;
      std::vector<double> x;
      for (const auto& [seed, v] : row.by_seed) x.push_back(v);
      row.summary = summarize(x);
      if (ref && &g != ref) row.against = compare_by_seed(row.by_seed, ref_values);
      rows.push_back(std::move(row));
    }
  }
  // One family per method: its comparisons with the reference in this table.
  for (const auto& g : groups) {
    std::vector<double> p;
    std::vector<Row*> of;
    for (auto& r : rows) {
      if (r.group != &g) continue;
      p.push_back(r.against.p);
      of.push_back(&r);
    }
    const auto holm = holm_adjust(p);
    for (size_t i = 0; i < of.size(); ++i) of[i]->holm = holm[i];
  }

  auto& md = out.markdown;
  md += fmt::format(
      "Measured on the runs' final checkpoints by `cdm certify --run DIR` (certificate.json: one-step "
      "condition, energy growth through the model and in the true environment, basin of attraction; "
      "docs/stability.md) and `cdm eval --run DIR --record` (evaluations.json: returns under each condition "
      "recorded; *return change* is a noisy condition's return minus the same episodes' without noise). Ratios "
      "are geometric means and their Δ a factor (compared on a log scale); fractions are in % (their intervals "
      "cut to [0, 100] %) and their Δ in points. Δ vs {}: paired by seed; paired t-test with, in brackets, "
      "the Holm–Bonferroni adjustment over the method's comparisons with {} in this table (one family per "
      "method); detectable Δ: what the paired test would find with 80 % power at α = 0.05.\n\n"
      "| measurement | method | runs | mean [95 % CI] | Δ vs {} (paired) [95 % CI] | paired p (Holm) | "
      "detectable Δ |\n|---|---|---|---|---|---|---|\n",
      reference, reference, reference);
  for (const auto& r : rows) {
    const auto& s = r.summary;
    // A fraction's interval is cut to [0, 1], where its values lie.
    const bool fraction = r.scale == Scale::kFraction;
    const double low = fraction ? std::max(0.0, s.ci_low) : s.ci_low;
    const double high = fraction ? std::min(1.0, s.ci_high) : s.ci_high;
    const std::string mean =
        s.n > 1 ? fmt::format("{} [{}, {}]", number(r.scale, s.mean), number(r.scale, low), number(r.scale, high))
                : number(r.scale, s.mean);
    const auto& c = r.against;
    const std::string diff =
        c.difference.n == 0   ? "—"
        : c.difference.n == 1 ? fmt::format("{} (1 seed)", difference(r.scale, c.difference.mean))
                              : fmt::format("{} [{}, {}] ({} seeds)", difference(r.scale, c.difference.mean),
                                            difference(r.scale, c.difference.ci_low),
                                            difference(r.scale, c.difference.ci_high), c.difference.n);
    const std::string detectable =
        !std::isfinite(c.detectable) ? "—"
        : r.scale == Scale::kRatio   ? fmt::format("×{:.3g}", std::exp(c.detectable))
        : r.scale == Scale::kFraction ? fmt::format("{:.1f}", 100 * c.detectable)
                                      : fmt::format("{:.3g}", c.detectable);
    md += fmt::format("| {} | {} | {} | {} | {} | {} | {} |\n", r.measurement, name(*r.group), s.n, mean, diff,
                      std::isfinite(c.p) ? fmt::format("{} ({})", fmt_p(c.p), fmt_p(r.holm)) : "—", detectable);
    const auto quoted = [](const std::string& t) {
      std::string q = "\"";
      for (char ch : t) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
      return q + "\"";
    };
    out.csv_rows += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", env, quoted(r.measurement),
                                quoted(r.group->label), s.n, csv_number(shown(r.scale, s.mean)),
                                csv_number(shown(r.scale, low)), csv_number(shown(r.scale, high)), c.pairs,
                                csv_number(shown(r.scale, c.difference.mean)),
                                csv_number(shown(r.scale, c.difference.ci_low)),
                                csv_number(shown(r.scale, c.difference.ci_high)), csv_number(c.p),
                                csv_number(r.holm), csv_number(shown(r.scale, c.detectable)));
  }
  md += "\n";
  return out;
}

}  // namespace cdm::experiments::report
