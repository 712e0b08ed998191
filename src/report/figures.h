#pragma once
// silo plot: the paper's figures from a sweep's results and its fits.json (silo analyze), drawn
// by gnuplot as PNG and SVG into DIR/figures/. Each figure's script (.gp) and data stay beside
// it, so a figure can be restyled and redrawn by hand. A figure whose configurations are not in
// the sweep is skipped and said so.
#include <string>
#include <vector>

namespace silo {

struct PlotResult {
  std::vector<std::string> drawn;    // figure paths without extension
  std::vector<std::string> skipped;  // "name: why"
};

PlotResult plot_results(const std::string& dir);

// Writes `script` (no terminal set) to base.gp and draws it as base.png and base.svg (gnuplot
// on the PATH, else it throws).
void draw_gnuplot(const std::string& base, const std::string& script, const std::string& size);

// Streamlines of a 2D field on a regular grid (field.csv), by midpoint integration of the
// bilinearly interpolated velocity from seeds along the top of the filled region (not of the
// field, which may reach above the free surface): "x,y" polylines separated by blank
// lines (gnuplot's format).
std::string streamlines(const std::string& field_csv_path, double step = 0.25, int max_points = 2000);

}  // namespace silo
