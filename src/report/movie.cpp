#include "src/report/movie.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include "src/sim/scenario.h"
#include "src/sim/vtk_output.h"

namespace silo {
namespace {

struct Rgb {
  unsigned char r, g, b;
};

// A short perceptual ramp (viridis, 5 stops), linearly interpolated.
Rgb colour(double s) {
  static const double stops[5][3] = {{68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
  s = std::clamp(s, 0.0, 1.0) * 4;
  const int k = std::min(3, static_cast<int>(s));
  const double f = s - k;
  auto mix = [&](int c) { return static_cast<unsigned char>(stops[k][c] + f * (stops[k + 1][c] - stops[k][c])); };
  return {mix(0), mix(1), mix(2)};
}

class Canvas {
 public:
  Canvas(int w, int h, double x0, double y0, double scale) : w_(w), h_(h), x0_(x0), y0_(y0), scale_(scale), px_(3u * w * h) {}
  void clear() { std::fill(px_.begin(), px_.end(), 255); }
  void disc(double x, double y, double r, Rgb c) {
    const double cx = (x - x0_) * scale_, cy = h_ - (y - y0_) * scale_, rr = std::max(0.7, r * scale_);
    for (int j = std::max(0, static_cast<int>(cy - rr)); j <= std::min(h_ - 1, static_cast<int>(cy + rr)); ++j)
      for (int i = std::max(0, static_cast<int>(cx - rr)); i <= std::min(w_ - 1, static_cast<int>(cx + rr)); ++i)
        if ((i + 0.5 - cx) * (i + 0.5 - cx) + (j + 0.5 - cy) * (j + 0.5 - cy) <= rr * rr) set(i, j, c);
  }
  void line(Vec2 a, Vec2 b, Rgb c) {
    const double len = std::hypot(b.x - a.x, b.y - a.y) * scale_;
    const int n = std::max(2, static_cast<int>(len * 2));
    for (int k = 0; k <= n; ++k) {
      const double t = static_cast<double>(k) / n;
      const double x = (a.x + t * (b.x - a.x) - x0_) * scale_, y = h_ - (a.y + t * (b.y - a.y) - y0_) * scale_;
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) set(static_cast<int>(x) + di, static_cast<int>(y) + dj, c);
    }
  }
  const std::vector<unsigned char>& pixels() const { return px_; }

 private:
  void set(int i, int j, Rgb c) {
    if (i < 0 || j < 0 || i >= w_ || j >= h_) return;
    const std::size_t k = 3 * (static_cast<std::size_t>(j) * static_cast<std::size_t>(w_) + static_cast<std::size_t>(i));
    px_[k] = c.r, px_[k + 1] = c.g, px_[k + 2] = c.b;
  }
  int w_, h_;
  double x0_, y0_, scale_;
  std::vector<unsigned char> px_;
};

std::FILE* ffmpeg(const std::string& args) {
  if (std::system("command -v ffmpeg > /dev/null 2>&1") != 0)
    throw std::runtime_error("silo movie needs ffmpeg (apt-get install ffmpeg)");
  std::FILE* p = popen(("ffmpeg -hide_banner -loglevel error -y " + args).c_str(), "w");
  if (!p) throw std::runtime_error("cannot start ffmpeg");
  return p;
}

}  // namespace

MovieResult make_movie(const std::string& dir, const MovieOptions& o) {
  const std::string dump = (std::filesystem::path(dir) / "dump").string();
  if (!std::filesystem::exists(std::filesystem::path(dump) / "grains.pvd"))
    throw std::runtime_error(dir + ": no snapshots (run with --dump N first)");
  std::vector<std::string> files;
  for (const auto& [t, f] : read_dump_index(dump))
    if (t >= o.from && t <= o.to) files.push_back((std::filesystem::path(dump) / f).string());
  if (files.empty()) throw ScenarioError(dir + ": no snapshot between --from " + std::to_string(o.from) + " and --to " + std::to_string(o.to));
  const std::vector<WallSegment> walls = read_dump_walls(dump);

  // Frame: the walls' x range, from below the outlet (-7) to above the first frame's top grain.
  double x0 = 1e300, x1 = -1e300;
  for (const auto& w : walls) x0 = std::min({x0, w.a.x, w.b.x}), x1 = std::max({x1, w.a.x, w.b.x});
  const DumpFrame first = read_dump_frame(files.front());
  double top = o.top;
  if (top <= 0) top = *std::max_element(first.y.begin(), first.y.end()) + 2;
  const double y0 = -7, margin = 1;
  x0 -= margin, x1 += margin;
  const double scale = o.height / (top - y0);
  const int width = 2 * static_cast<int>(std::ceil((x1 - x0) * scale / 2)), height = 2 * (o.height / 2);

  // Colour scale: the 99th percentile of the speeds over (a sample of) the frames.
  std::vector<double> speeds;
  for (std::size_t k = 0; k < files.size(); k += std::max<std::size_t>(1, files.size() / 20)) {
    const DumpFrame f = read_dump_frame(files[k]);
    speeds.insert(speeds.end(), f.speed.begin(), f.speed.end());
  }
  std::sort(speeds.begin(), speeds.end());
  const double vmax = std::max(1e-9, speeds[static_cast<std::size_t>(0.99 * static_cast<double>(speeds.size() - 1))]);

  MovieResult res;
  res.width = width, res.height = height;
  res.mp4 = (std::filesystem::path(dir) / "movie.mp4").string();
  res.png = (std::filesystem::path(dir) / "last_frame.png").string();
  char size[64];
  std::snprintf(size, sizeof size, "%dx%d", width, height);
  const std::string raw = std::string("-f rawvideo -pix_fmt rgb24 -s ") + size;
  std::FILE* video = ffmpeg(raw + " -r " + std::to_string(o.fps) + " -i - -c:v libx264 -pix_fmt yuv420p '" + res.mp4 + ".tmp.mp4'");
  Canvas canvas(width, height, x0, y0, scale);
  for (const auto& file : files) {
    const DumpFrame f = read_dump_frame(file);
    canvas.clear();
    for (std::size_t i = 0; i < f.x.size(); ++i) canvas.disc(f.x[i], f.y[i], f.radius[i], colour(f.speed[i] / vmax));
    for (const auto& w : walls) canvas.line(w.a, w.b, {0, 0, 0});
    std::fwrite(canvas.pixels().data(), 1, canvas.pixels().size(), video);
    ++res.frames;
  }
  if (pclose(video) != 0) throw std::runtime_error("ffmpeg failed writing " + res.mp4);
  std::filesystem::rename(res.mp4 + ".tmp.mp4", res.mp4);
  std::FILE* still = ffmpeg(raw + " -i - -frames:v 1 '" + res.png + ".tmp.png'");
  std::fwrite(canvas.pixels().data(), 1, canvas.pixels().size(), still);
  if (pclose(still) != 0) throw std::runtime_error("ffmpeg failed writing " + res.png);
  std::filesystem::rename(res.png + ".tmp.png", res.png);
  return res;
}

}  // namespace silo
