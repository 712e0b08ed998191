#pragma once
// `silo movie DIR`: the snapshots of DIR/dump rendered into DIR/movie.mp4 (H.264, through
// Debian's ffmpeg) and the last frame into DIR/last_frame.png. Grains are drawn as discs
// coloured by speed (blue slow, yellow fast; the scale is the 99th percentile over the frames),
// walls in black.
#include <string>

namespace silo {

struct MovieOptions {
  double fps = 25;
  double from = -1, to = 1e300;  // time window (simulated time)
  int height = 720;              // pixels; the width follows the silo's aspect ratio
  double top = -1;               // highest y shown (default: the highest grain of the first frame + 2)
};

struct MovieResult {
  int frames = 0;
  int width = 0, height = 0;
  std::string mp4, png;
};

MovieResult make_movie(const std::string& results_dir, const MovieOptions& options);

}  // namespace silo
