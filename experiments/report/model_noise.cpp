#include "experiments/report/model_noise.h"

#include <cmath>
#include <cstdlib>
#include <map>

#include <fmt/format.h>

#include "experiments/report/format.h"

#include "experiments/report/settings.h"

namespace cdm::experiments::report {
namespace {

constexpr const char* kKey = "model.noise";

// The group's model noise (NaN when its algorithm has no model.noise) and its other settings.
std::pair<double, std::string> noise_and_rest(const Group& g) {
  KeyValues rest;
  double noise = NAN;
  for (auto& kv : setting_values(g.runs.front()->config)) {
    if (kv.first == kKey) {
      noise = std::strtod(kv.second.c_str(), nullptr);
    } else {
      rest.push_back(std::move(kv));
    }
  }
  return {noise, joined(rest)};
}

struct NoiseRow {
  const Group* noisy = nullptr;
  const Group* clean = nullptr;
  double noise = 0.0;
  std::map<uint64_t, double> kept;  // by seed
  Summary summary{0, NAN, NAN, NAN, NAN};
  SeedComparison against;
  double holm = NAN;
};

std::string pct(double x) { return std::isfinite(x) ? fmt::format("{:.1f} %", 100 * x) : "—"; }
std::string points(double x) { return std::isfinite(x) ? fmt::format("{:+.1f}", 100 * x) : "—"; }

double mean_of(const std::map<uint64_t, double>& m) {
  double s = 0.0;
  for (const auto& [seed, v] : m) s += v;
  return m.empty() ? NAN : s / static_cast<double>(m.size());
}

}  // namespace

ModelNoiseTable model_noise_table(const std::vector<Group>& groups, const std::string& env, double random,
                                  const std::string& reference,
                                  const std::function<std::string(const Group&)>& name) {
  ModelNoiseTable out;
  if (!std::isfinite(random)) return out;
  std::vector<NoiseRow> rows;
  for (const auto& g : groups) {
    if (g.env != env) continue;
    const auto [noise, rest] = noise_and_rest(g);
    if (!(noise > 0)) continue;
    for (const auto& c : groups) {
      if (c.env != env || c.algo != g.algo) continue;
      const auto [clean_noise, clean_rest] = noise_and_rest(c);
      if (clean_noise != 0.0 || clean_rest != rest) continue;
      NoiseRow row;
      row.noisy = &g;
      row.clean = &c;
      row.noise = noise;
      const auto clean = finals_by_seed(c);
      for (const auto& [seed, r] : finals_by_seed(g)) {
        const auto it = clean.find(seed);
        if (it != clean.end() && it->second != random) row.kept[seed] = (r - random) / (it->second - random);
      }
      if (row.kept.empty()) break;
      std::vector<double> k;
      for (const auto& [seed, v] : row.kept) k.push_back(v);
      row.summary = summarize(k);
      rows.push_back(std::move(row));
      break;
    }
  }
  if (rows.empty()) return out;
  for (auto& r : rows) {
    if (r.clean->label == reference) continue;
    for (const auto& ref : rows) {
      if (ref.clean->label == reference && ref.noise == r.noise) r.against = compare_by_seed(r.kept, ref.kept);
    }
  }
  std::vector<double> p;
  for (const auto& r : rows) p.push_back(r.against.p);
  const auto holm = holm_adjust(p);
  for (size_t i = 0; i < rows.size(); ++i) rows[i].holm = holm[i];

  auto& md = out.markdown;
  md += fmt::format(
      "Performance kept under model noise: each group trained with `model.noise` = s (N(0, (s·std_i)²) added to "
      "every next state its model simulates) beside the group of the same settings trained without it; per "
      "seed, kept = (R_noise − R_random) / (R_clean − R_random) of the final returns, R_random = {:.1f}. Δ kept "
      "vs {}: the method's kept fraction minus {}'s at the same noise, paired by seed (points); paired t-test "
      "with the Holm–Bonferroni adjustment over this table's comparisons in brackets.\n\n"
      "| method | model noise | seeds | final, clean | final, noisy | kept [95 % CI] | Δ kept vs {} (paired) "
      "[95 % CI] | paired p (Holm) | detectable Δ |\n|---|---|---|---|---|---|---|---|---|\n",
      random, reference, reference, reference);
  for (const auto& r : rows) {
    const auto& s = r.summary;
    const auto clean = finals_by_seed(*r.clean), noisy = finals_by_seed(*r.noisy);
    std::map<uint64_t, double> clean_paired, noisy_paired;
    for (const auto& [seed, v] : r.kept) {
      clean_paired[seed] = clean.at(seed);
      noisy_paired[seed] = noisy.at(seed);
    }
    const std::string kept =
        s.n > 1 ? fmt::format("{} [{}, {}]", pct(s.mean), pct(s.ci_low), pct(s.ci_high)) : pct(s.mean);
    const auto& c = r.against;
    const std::string diff = c.difference.n == 0 ? "—"
                             : c.difference.n == 1
                                 ? fmt::format("{} (1 seed)", points(c.difference.mean))
                                 : fmt::format("{} [{}, {}] ({} seeds)", points(c.difference.mean),
                                               points(c.difference.ci_low), points(c.difference.ci_high), c.difference.n);
    md += fmt::format("| {} | {} | {} | {:.1f} | {:.1f} | {} | {} | {} | {} |\n", name(*r.clean), r.noise, s.n,
                      mean_of(clean_paired), mean_of(noisy_paired), kept, diff,
                      std::isfinite(c.p) ? fmt::format("{} ({})", fmt_p(c.p), fmt_p(r.holm)) : "—",
                      std::isfinite(c.detectable) ? fmt::format("{:.1f}", 100 * c.detectable) : "—");
    out.csv_rows += fmt::format("{},\"{}\",{},{},{},{},{},{},{},{},{},{},{},{},{}\n", env, r.clean->label, r.noise,
                                s.n, csv_number(mean_of(clean_paired)), csv_number(mean_of(noisy_paired)),
                                csv_number(s.mean), csv_number(s.ci_low), csv_number(s.ci_high),
                                csv_number(c.difference.mean), csv_number(c.difference.ci_low),
                                csv_number(c.difference.ci_high), csv_number(c.p), csv_number(r.holm),
                                csv_number(c.detectable));
  }
  md += "\n";
  return out;
}

}  // namespace cdm::experiments::report
