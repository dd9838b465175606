#pragma once
// PNG figures drawn by gnuplot: the data and the script of each figure are written next to it
// (`<name>.dat`, `<name>.gp`), so a figure can be restyled and redrawn by hand.

#include <string>
#include <vector>

namespace cdm::experiments::report {

// One line, with an optional shaded band [low, high] (empty: none). Non-finite points are skipped.
// `colour` picks the line's colour from the palette (−1: by its position in the panel), so that a
// method keeps its colour across panels.
struct Series {
  std::string title;
  std::vector<double> x, y, low, high;
  int colour = -1;
};

// A horizontal reference line across a panel, dashed, labelled in the key: the random policy's
// return, a published value, the contraction rate α².
struct Guide {
  std::string title;
  double y = 0.0;
};

// The series are drawn in order, the last on top.
struct Panel {
  std::string title, xlabel, ylabel;
  std::vector<Series> series;
  bool log_y = false;
  std::vector<Guide> guides;
};

struct Figure {
  std::string path;      // the PNG
  std::string gnuplot = "gnuplot";  // the program
};

// Draws `panels` in a grid of `columns` columns. Throws cdm::InputError when gnuplot is missing or
// fails (its message included).
void draw_lines(const Figure& figure, const std::vector<Panel>& panels, int columns = 1);

struct Estimate {
  std::string label;
  double value = 0.0, low = 0.0, high = 0.0;  // the value and its interval
};
// One chart per panel: each value as a point with its interval, one panel per title.
void draw_estimates(const Figure& figure, const std::vector<std::string>& titles, const std::string& ylabel,
               const std::vector<std::vector<Estimate>>& estimates, int columns = 1);

}  // namespace cdm::experiments::report
