// The field figure's streamlines start where the grains are: below the free surface of the
// filled region, whatever the field's top, and follow the flow down to the outlet.
#include <fstream>
#include <sstream>

#include <doctest/doctest.h>

#include "src/report/figures.h"
#include "tests/helpers.h"

TEST_SUITE_BEGIN("fast");

TEST_CASE("streamlines_are_seeded_inside_the_filled_region_below_the_free_surface") {
  // A 20 x 60 field filled to y = 30 and empty above, flowing straight down in the fill.
  const std::string path = silo::test::scratch_path("field.csv");
  {
    std::ofstream f(path);
    f << "x,y,vx,vy,speed,phi,vy_stderr,phi_stderr,weight\n";
    for (int j = 0; j < 60; ++j)
      for (int i = 0; i < 20; ++i) {
        const double x = -9.5 + i, y = 0.5 + j;
        const bool filled = y < 30;
        f << x << ',' << y << ',' << 0 << ',' << (filled ? -1.0 : 0.0) << ',' << (filled ? 1.0 : 0.0) << ','
          << (filled ? 0.8 : 0.0) << ",0.01,0.01," << (filled ? 100 : 0) << '\n';
      }
  }
  const std::string lines = silo::streamlines(path);
  REQUIRE_FALSE(lines.empty());
  // Every line starts at the fill's top row or below it, and runs down.
  std::istringstream in(lines);
  std::string row;
  int starts = 0;
  bool first = true;
  double y_first = 0, y_last = 0;
  while (std::getline(in, row)) {
    if (row.empty()) {
      if (!first) {
        CHECK(y_last < y_first - 10);
        ++starts;
      }
      first = true;
      continue;
    }
    const double y = std::stod(row.substr(row.find(',') + 1));
    if (first) {
      y_first = y, first = false;
      CHECK(y < 30);
    }
    y_last = y;
  }
  CHECK(starts >= 5);
}

TEST_SUITE_END();
