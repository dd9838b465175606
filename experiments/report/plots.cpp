#include "experiments/report/plots.h"

#include <array>
#include <cmath>
#include <limits>
#include <filesystem>

#include <fmt/format.h>

#include "cdm/core/atomic_file.h"
#include "cdm/core/error.h"
#include "experiments/process.h"

namespace fs = std::filesystem;

namespace cdm::experiments::report {
namespace {

// A gnuplot single-quoted string.
std::string q(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

// Ten colours that tell lines apart (Tableau 10); after them the dash pattern changes.
constexpr std::array<const char*, 10> kColours{"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                                 "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
const char* colour_of(size_t i) { return kColours[i % kColours.size()]; }

std::string number(double x) { return std::isfinite(x) ? fmt::format("{:.9g}", x) : std::string("NaN"); }

std::string header(const Figure& f, int rows, int columns) {
  const int w = columns * 640, h = rows * 420;
  // Every path is relative to the figure's folder, where gnuplot runs (run_gnuplot), so that the
  // script redraws the figure wherever the folder is: `gnuplot NAME.gp` inside it.
  const std::string png = fs::path(f.path).filename().string();
  return fmt::format("# {}: run in this folder, `gnuplot {}.gp`\n"
                     "set terminal pngcairo size {},{} noenhanced font ',10'\nset output {}\nset grid\n"
                     "set datafile missing 'NaN'\n{}",
                     png, fs::path(f.path).stem().string(), w, h, q(png),
                     rows * columns > 1 ? fmt::format("set multiplot layout {},{}\n", rows, columns) : "");
}

void run_gnuplot(const Figure& f, const std::string& script, const std::string& data) {
  const fs::path png(f.path);
  const auto base = png.parent_path() / png.stem();
  write_text_atomic(base.string() + ".dat", data);
  write_text_atomic(base.string() + ".gp", script);
  std::error_code ec;
  fs::remove(f.path, ec);  // a figure of an earlier report is not this one
  std::string out;
  const fs::path folder = fs::absolute(png).parent_path();
  // A program named by a relative path is found from here, not from the figure's folder.
  const std::string program =
      f.gnuplot.find('/') == std::string::npos ? f.gnuplot : fs::absolute(f.gnuplot).string();
  const int code = run_shell("cd " + shell_quote(folder.string()) + " && " + shell_quote(program) + " " +
                                 shell_quote(png.stem().string() + ".gp"),
                             out);
  if (code == 127) {
    throw InputError(fmt::format("'{}' was not found: the plots need gnuplot (apt-get install gnuplot-nox; "
                                 "`cdm report --no-plots` writes the tables alone)",
                                 f.gnuplot));
  }
  if (code != 0 || !fs::exists(f.path)) {
    throw InputError(fmt::format("gnuplot failed on {}.gp (exit {}): {}", base.string(), code, out));
  }
}

}  // namespace

void draw_lines(const Figure& f, const std::vector<Panel>& panels, int columns) {
  columns = std::max(1, std::min(columns, static_cast<int>(panels.size())));
  const int rows = (static_cast<int>(panels.size()) + columns - 1) / columns;
  std::string script = header(f, rows, columns), data;
  const std::string dat = fs::path(f.path).stem().string() + ".dat";
  int block = 0;
  for (const auto& panel : panels) {
    script += fmt::format("set title {}\nset xlabel {}\nset ylabel {}\nset key below\n{}\n", q(panel.title),
                          q(panel.xlabel), q(panel.ylabel), panel.log_y ? "set logscale y" : "unset logscale y");
    // The axis spans the lines, not their bands: the t-interval of two or three seeds is many times
    // their spread and would flatten every line; a band reaching beyond the axis is cut at its edge.
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const auto& s : panel.series) {
      for (double y : s.y) {
        if (std::isfinite(y) && (!panel.log_y || y > 0)) {
          lo = std::min(lo, y);
          hi = std::max(hi, y);
        }
      }
    }
    for (const auto& g : panel.guides) {
      if (std::isfinite(g.y) && (!panel.log_y || g.y > 0)) {
        lo = std::min(lo, g.y);
        hi = std::max(hi, g.y);
      }
    }
    // On a log axis the margin is a factor, and a band's non-positive low end (a t-interval wider
    // than its mean) is drawn at the axis' floor: gnuplot has no place for it on a log scale.
    double floor = 0;
    script += "set ytics autofreq\n";  // a panel's own labels, not those a log panel before it set
    if (std::isfinite(lo) && hi > lo && !panel.log_y) {
      const double margin = 0.08 * (hi - lo);
      script += fmt::format("set yrange [{}:{}]\n", number(lo - margin), number(hi + margin));
    } else if (std::isfinite(lo) && panel.log_y) {
      const double margin = std::pow(std::max(hi / lo, 1.0 + 1e-9), 0.08) * 1.05;
      floor = lo / margin;
      const double ceiling = hi * margin;
      script += fmt::format("set yrange [{}:{}]\n", number(floor), number(ceiling));
      // Labels at 1, 2, 3 and 5 of every decade on an axis of up to three decades: gnuplot labels
      // only the decades, which leaves an axis spanning less than one with a single label or none.
      // A wider axis keeps gnuplot's decades.
      if (std::log10(ceiling / floor) <= 3) {
        std::string tics;
        for (int e = static_cast<int>(std::floor(std::log10(floor))); std::pow(10.0, e) <= ceiling; ++e) {
          for (double m : {1.0, 2.0, 3.0, 5.0}) {
            const double t = m * std::pow(10.0, e);
            if (t >= floor && t <= ceiling) tics += fmt::format("{}{}", tics.empty() ? "" : ", ", number(t));
          }
        }
        if (!tics.empty()) script += "set ytics (" + tics + ")\n";
      }
    } else {
      script += "set yrange [*:*]\n";
    }
    std::string plot;
    size_t colour = 0;
    for (const auto& s : panel.series) {
      const bool band = !s.low.empty();
      int points = 0;
      for (size_t i = 0; i < s.x.size(); ++i) {
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
        if (panel.log_y && s.y[i] <= 0) continue;
        double low = band ? s.low[i] : 0;
        if (band && floor > 0 && !(low > floor)) low = floor;
        data += fmt::format("{} {} {} {}\n", number(s.x[i]), number(s.y[i]), band ? number(low) : "NaN",
                            band ? number(s.high[i]) : "NaN");
        ++points;
      }
      if (points == 0) data += "NaN NaN NaN NaN\n";
      data += "\n\n";
      // A series without a finite point (a loss not yet computed, as in a run still in its warm-up)
      // keeps its data block, so the blocks stay numbered, but is not plotted: gnuplot refuses a
      // plot whose every series is empty.
      if (points == 0) {
        ++block;
        ++colour;
        continue;
      }
      // The series' own colour where it has one (a method keeps its colour in every figure), its
      // place in the panel otherwise; its band takes the same.
      const size_t c = s.colour >= 0 ? static_cast<size_t>(s.colour) : colour;
      if (band) {
        plot += fmt::format("{}{} index {} using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb {} "
                            "notitle",
                            plot.empty() ? "" : ", ", q(dat), block, q(colour_of(c)));
      }
      // A series of one or two points (a run with one evaluation) shows them.
      plot += fmt::format("{}{} index {} using 1:2 with {} lw 2 lc rgb {} dt {} title {}", plot.empty() ? "" : ", ",
                          q(dat), block, points <= 2 ? "linespoints pt 7 ps 1.2" : "lines", q(colour_of(c)),
                          1 + c / kColours.size(), q(s.title));
      ++block;
      ++colour;
    }
    // Guides: dashed grey shades, darkest first.
    static constexpr std::array<const char*, 3> kGuideColours{"#222222", "#666666", "#999999"};
    size_t guide = 0;
    for (const auto& g : panel.guides) {
      if (!std::isfinite(g.y) || (panel.log_y && g.y <= 0)) continue;
      plot += fmt::format("{}{} with lines dt 2 lw 1.5 lc rgb {} title {}", plot.empty() ? "" : ", ", number(g.y),
                          q(kGuideColours[guide % kGuideColours.size()]), q(g.title));
      ++guide;
    }
    // A panel with nothing to draw says so on fixed axes (gnuplot refuses to autoscale nothing).
    script += plot.empty() ? "set label 1 'no data' at graph 0.5,0.5 center\nset xrange [0:1]\nset yrange [0:1]\n"
                             "plot -1 notitle\nunset label 1\nset xrange [*:*]\n"
                           : "plot " + plot + "\n";
  }
  if (rows * columns > 1) script += "unset multiplot\n";
  run_gnuplot(f, script, data);
}

void draw_estimates(const Figure& f, const std::vector<std::string>& titles, const std::string& ylabel,
               const std::vector<std::vector<Estimate>>& bars, int columns) {
  columns = std::max(1, std::min(columns, static_cast<int>(titles.size())));
  const int rows = (static_cast<int>(titles.size()) + columns - 1) / columns;
  std::string script = header(f, rows, columns), data;
  const std::string dat = fs::path(f.path).stem().string() + ".dat";
  script += "set xtics rotate by -30 left\nunset key\nset yrange [*:*]\n";
  for (size_t p = 0; p < titles.size(); ++p) {
    for (size_t i = 0; i < bars[p].size(); ++i) {
      const auto& b = bars[p][i];
      std::string label = b.label;
      for (auto& c : label) c = c == '"' ? '\'' : c;
      data += fmt::format("{} {} {} {} \"{}\"\n", i, number(b.value), number(b.low), number(b.high), label);
    }
    if (bars[p].empty()) data += "0 NaN NaN NaN \"none\"\n";
    data += "\n\n";
    script += fmt::format("set title {}\nset ylabel {}\nset xrange [-0.7:{}]\n", q(titles[p]), q(ylabel),
                          static_cast<double>(std::max<size_t>(bars[p].size(), 1)) - 0.3);
    // Points with their interval rather than bars: returns may be negative, and a bar's base at 0
    // would mean nothing.
    script += fmt::format("plot {} index {} using 1:2:3:4:xtic(5) with yerrorbars lc 1 lw 2 pt 7 ps 1.5\n", q(dat), p);
  }
  if (rows * columns > 1) script += "unset multiplot\n";
  run_gnuplot(f, script, data);
}

}  // namespace cdm::experiments::report
