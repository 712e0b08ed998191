#include "src/report/figures.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <tuple>

#include <nlohmann/json.hpp>

#include "src/analysis/analysis.h"
#include "src/analysis/paper_fits.h"
#include "src/core/atomic_file.h"

namespace silo {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string num(double v) {
  std::ostringstream o;
  o.precision(10);
  o << v;
  return o.str();
}

double param(const json& fit, const std::string& p) {
  return fit.at("parameters").at(p).at("value").is_number() ? fit["parameters"][p]["value"].get<double>() : NAN;
}

void draw(const std::string& base, const std::string& script, const std::string& size) { draw_gnuplot(base, script, size); }

struct Config {
  std::string folder;
  double D;
  double phi0;  // solid fraction at the outlet centre (the scaling of Eqs. 11 and 12)
};

// The configurations of one family value, by outlet width.
std::vector<Config> family(const json& sweep, char by, double value, const std::string& dir) {
  std::vector<Config> out;
  for (const auto& c : sweep.at("configurations"))
    if (c.at("by").get<std::string>()[0] == by && std::fabs(c.at("value").get<double>() - value) < 1e-9 &&
        fs::exists(dir + "/" + c.at("folder").get<std::string>() + "/profile.csv")) {
      const std::string folder = c.at("folder").get<std::string>();
      out.push_back({folder, c.at("outlet_width").get<double>(), centre_solid_fraction(read_config_result(dir + "/" + folder, folder))});
    }
  return out;
}

// One panel: a column of each configuration's profile.csv against xbar (column 2).
// `y` is a gnuplot expression of the columns with D substituted.
std::string profile_plot(const std::vector<Config>& cs, const std::string& dir, const std::string& y,
                         const std::string& err, const std::string& extra) {
  std::string s = "plot ";
  int k = 1;
  for (const auto& c : cs) {
    std::string yy = y, ee = err;
    for (auto* t : {&yy, &ee}) {
      for (std::size_t p; (p = t->find("PHI0_")) != std::string::npos;) t->replace(p, 5, num(c.phi0));
      for (std::size_t p; (p = t->find("D_")) != std::string::npos;) t->replace(p, 2, num(c.D));
    }
    s += "'" + dir + "/" + c.folder + "/profile.csv' skip 1 using 2:(" + yy + "):(" + ee + ") with yerrorbars pt " +
         std::to_string(4 + (k % 10)) + " ps 0.7 lc " + std::to_string(k) + " title 'D = " + num(c.D) + "', ";
    ++k;
  }
  s += extra.empty() ? "1/0 notitle\n" : extra + "\n";
  return s;
}

// pw: the models' power of a base that is negative outside the outlet; 0 there, and only |x| <= 1 drawn.
// The profiles vanish towards the corners, so the bottom centre of each panel is free for the key.
const char* kCommon = "set datafile separator ','\nset key bottom center maxrows 5 samplen 2 spacing 1.1 font ',9'\nset grid\nset samples 400\n"
                      "pw(b, e) = (b > 0 ? b**e : 0)\nin(x) = (abs(x) <= 1 ? 1 : 1/0)\n";

// Eqs. (7), (8), (11), (12) as gnuplot expressions of x, and the style of the published curves.
std::string eq7_of(double alpha1, double alpha2, double nu) {
  return "in(x)*" + num(alpha1) + "*pw(1-" + num(alpha2) + "*x**2, " + num(nu) + ")";
}
std::string eq8_of(const std::vector<double>& p) {  // alpha, beta, gamma, mu
  return "in(x)*(" + num(p[0]) + "*x+" + num(p[1]) + "*pw(1-" + num(p[2]) + "*x**2, " + num(p[3]) + "))";
}
std::string eq12_of(double xi, double C) { return "pw(1-x**2, " + num(xi) + ")*exp(-(" + num(C) + ")*x)"; }
const char* kPublished = " lw 1 dt 2 lc rgb 'gray40' title 'published'";

}  // namespace

std::string streamlines(const std::string& path, double step, int max_points) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::string line;
  std::getline(in, line);
  std::vector<double> xs, ys, vx, vy, phi;
  while (std::getline(in, line)) {
    double v[6];  // x, y, vx, vy, speed, phi
    const char* p = line.c_str();
    for (double& x : v) {
      char* end;
      x = std::strtod(p, &end);
      p = *end ? end + 1 : end;
    }
    xs.push_back(v[0]), ys.push_back(v[1]), vx.push_back(v[2]), vy.push_back(v[3]), phi.push_back(v[5]);
  }
  if (xs.size() < 4) return "";
  // The grid: row-major, x fastest.
  const double x0 = xs.front(), y0 = ys.front();
  std::size_t nx = 1;
  while (nx < xs.size() && ys[nx] == y0) ++nx;
  const std::size_t ny = xs.size() / nx;
  const double w = xs[1] - x0;
  auto velocity = [&](double x, double y, double& u, double& v) {
    const double fx = (x - x0) / w, fy = (y - y0) / w;
    if (fx < 0 || fy < 0 || fx > static_cast<double>(nx - 1) || fy > static_cast<double>(ny - 1)) return false;
    const auto i = std::min(static_cast<std::size_t>(fx), nx - 2), j = std::min(static_cast<std::size_t>(fy), ny - 2);
    const double tx = fx - static_cast<double>(i), ty = fy - static_cast<double>(j);
    auto at = [&](const std::vector<double>& f, std::size_t a, std::size_t b) { return f[b * nx + a]; };
    auto lerp = [&](const std::vector<double>& f) {
      return (1 - ty) * ((1 - tx) * at(f, i, j) + tx * at(f, i + 1, j)) + ty * ((1 - tx) * at(f, i, j + 1) + tx * at(f, i + 1, j + 1));
    };
    u = lerp(vx), v = lerp(vy);
    return std::isfinite(u) && std::isfinite(v) && std::hypot(u, v) > 1e-6;
  };
  // Each streamline starts where there is flow: below the highest row of its column that is
  // filled (phi above half the field's largest), not at the field's top, which may lie above the
  // free surface.
  double phi_max = 0;
  for (double f : phi)
    if (std::isfinite(f)) phi_max = std::max(phi_max, f);
  auto seed_height = [&](double x) -> double {
    const auto i = std::min(static_cast<std::size_t>(std::max(0.0, std::round((x - x0) / w))), nx - 1);
    for (std::size_t j = ny; j-- > 0;)
      if (std::isfinite(phi[j * nx + i]) && phi[j * nx + i] > 0.5 * phi_max) return y0 + (static_cast<double>(j) - 0.5) * w;
    return NAN;
  };
  std::ostringstream out;
  for (double sx = x0 + w; sx < x0 + static_cast<double>(nx - 1) * w; sx += 2 * w) {
    double x = sx, y = seed_height(sx);
    if (!std::isfinite(y)) continue;
    for (int k = 0; k < max_points; ++k) {
      out << x << ',' << y << '\n';
      double u, v, u2, v2;
      if (!velocity(x, y, u, v)) break;
      const double s = step / std::hypot(u, v);  // fixed arc length per step
      if (!velocity(x + 0.5 * s * u, y + 0.5 * s * v, u2, v2)) break;
      const double s2 = step / std::hypot(u2, v2);
      x += s2 * u2, y += s2 * v2;
    }
    out << "\n\n";
  }
  return out.str();
}

namespace {

// A canvas with the field's own aspect ratio (set size ratio -1), room for the colour box and labels.
std::string field_canvas(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  while (std::getline(in, line)) {
    char* end;
    const double x = std::strtod(line.c_str(), &end);
    const double y = std::strtod(end + 1, nullptr);
    x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
  }
  if (!(x1 > x0 && y1 > y0)) return "700,900";
  const int width = 900;
  const int height = static_cast<int>(std::clamp(140 + 780 * (y1 - y0) / (x1 - x0), 300.0, 1400.0));
  return std::to_string(width) + "," + std::to_string(height);
}

}  // namespace

// Draws `script` (no terminal set) twice: PNG and SVG.
void draw_gnuplot(const std::string& base, const std::string& script, const std::string& size) {
  write_file_atomically(base + ".gp", script);
  for (const auto& [term, ext] : {std::pair{"pngcairo size " + size + " font ',10'", ".png"},
                                  std::pair{"svg size " + size + " font 'Sans,10'", ".svg"}}) {
    const std::string cmd = "gnuplot -e \"set terminal " + term + "; set output '" + base + ext + "'\" '" + base + ".gp'";
    if (std::system(cmd.c_str()) != 0) throw std::runtime_error("gnuplot failed on " + base + ".gp");
  }
}

namespace {

// One run's folder: its outlet profile (v_y and phi against xhat, with their errors), its field
// near the outlet with streamlines, and member 0's grains.
PlotResult plot_run(const std::string& dir, const std::string& out) {
  fs::create_directories(out);
  PlotResult r;
  const std::string profile = "'" + dir + "/profile.csv' skip 1";
  draw(out + "/profile",
       std::string(kCommon) + "set multiplot layout 1,2\nset xlabel 'x̂ = 2(x - e)/D'\nset xrange [-1.5:1.5]\n"
           "set ylabel '-v_y'\nset title 'outlet velocity'\nplot " + profile +
           " using 2:(-$3):4 with yerrorlines pt 7 title '-v_y'\n"
           "set ylabel 'φ'\nset title 'outlet solid fraction'\nplot " + profile +
           " using 2:5:6 with yerrorlines pt 7 title 'φ'\nunset multiplot\n",
       "1000,420");
  r.drawn.push_back(out + "/profile");
  const std::string field = dir + "/field.csv";
  if (fs::exists(field)) {
    write_file_atomically(out + "/field_streamlines.dat", streamlines(field));
    draw(out + "/field", "set datafile separator ','\nset size ratio -1\nset xlabel 'x'\nset ylabel 'y'\n"
                         "set cblabel 'v = (v_x^2 + v_y^2)^{1/2}' offset 1.5,0\nset palette rgb 33,13,10\n"
                         "set title 'velocity magnitude and streamlines'\nplot '" + field +
                         "' skip 1 using 1:2:5 with image notitle, '" + out +
                         "/field_streamlines.dat' using 1:2 with lines lc rgb 'white' lw 1 notitle\n",
         field_canvas(field));
    r.drawn.push_back(out + "/field");
  } else {
    r.skipped.push_back("field: no field.csv (sampling.field_top = 0)");
  }
  if (fs::exists(dir + "/snapshot.csv")) {
    draw(out + "/snapshot", "set datafile separator ','\nset size ratio -1\nset xlabel 'x'\nset ylabel 'y'\nunset key\n"
                            "set cblabel 'speed'\nset palette rgb 33,13,10\nset style fill solid noborder\n"
                            "set title 'member 0 at the end of sampling'\nplot '" + dir +
                            "/snapshot.csv' skip 1 using 2:3:7:(sqrt($4**2+$5**2)) with circles lc palette\n",
         "600,1000");
    r.drawn.push_back(out + "/snapshot");
  } else {
    r.skipped.push_back("snapshot: no snapshot.csv");
  }
  return r;
}

}  // namespace

namespace {

// A clogging sweep's figures from its fits.json: each configuration's avalanche sizes as
// P(S >= s) on a log scale (an exponential law is a straight line), and <s> against D with the
// two laws fitted to it.
PlotResult plot_clogging(const json& fits, const std::string& out) {
  PlotResult r;
  fs::create_directories(out);
  std::string plots;
  for (const auto& c : fits.at("configurations")) {
    std::vector<double> s = c.at("sizes").get<std::vector<double>>();
    if (s.empty()) continue;
    std::sort(s.begin(), s.end());
    std::ostringstream csv;
    csv << "size,ccdf\n";
    for (std::size_t k = 0; k < s.size(); ++k) csv << s[k] << ',' << static_cast<double>(s.size() - k) / static_cast<double>(s.size()) << '\n';
    const std::string file = out + "/avalanches_" + c.at("folder").get<std::string>() + ".csv";
    write_file_atomically(file, csv.str());
    plots += (plots.empty() ? "plot " : ", ") + std::string("'") + file + "' using 1:2 with linespoints pt 7 ps 0.5 title 'D = " +
             num(c.at("outlet_width").get<double>()) + (c.at("obstacle") == "none" ? "" : ", obstacle " + c.at("obstacle").get<std::string>()) + "'";
  }
  if (plots.empty()) {
    r.skipped.push_back("avalanche_sizes: no avalanches yet");
    return r;
  }
  draw(out + "/avalanche_sizes", std::string(kCommon) + "set key top right\nset logscale y\nset xlabel 'avalanche size s (grains)'\n"
       "set ylabel 'P(S >= s)'\n" + plots + "\n", "640,460");
  r.drawn.push_back(out + "/avalanche_sizes");
  std::string mean_plots;
  for (const auto& [obstacle, law] : fits.at("mean_size_against_width").items()) {
    std::ostringstream csv;
    csv << "D,mean,error\n";
    for (const auto& c : fits.at("configurations"))
      if (c.at("obstacle") == obstacle && c["mean_size"]["value"].is_number() && c["mean_size"]["error"].is_number())
        csv << c["outlet_width"].get<double>() << ',' << c["mean_size"]["value"].get<double>() << ',' << c["mean_size"]["error"].get<double>() << '\n';
    std::string tag = obstacle;
    for (char& ch : tag)
      if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
    const std::string file = out + "/mean_size_" + tag + ".csv";
    write_file_atomically(file, csv.str());
    mean_plots += (mean_plots.empty() ? "plot " : ", ") + std::string("'") + file + "' using 1:2:3 with yerrorbars pt 7 title 'obstacle " + obstacle + "'";
    auto p = [](const json& f, const char* name) { return f["parameters"][name]["value"].get<double>(); };
    if (law["exponential"].is_object() && law["exponential"].value("converged", false))
      mean_plots += ", exp(" + num(p(law["exponential"], "lnA")) + " + " + num(p(law["exponential"], "C")) + "*x**2) with lines dt 2 title 'A exp(C D^2)'";
    if (law["power_law"].is_object() && law["power_law"].value("converged", false))
      mean_plots += ", (x < " + num(p(law["power_law"], "D_c")) + " ? exp(" + num(p(law["power_law"], "lnA")) + ")*(" +
                    num(p(law["power_law"], "D_c")) + " - x)**(-" + num(p(law["power_law"], "gamma")) + ") : 1/0) with lines dt 3 title 'A (D_c - D)^{-gamma}'";
  }
  // An arch over the grains: each configuration's pictured clog, the arch's grains in red.
  for (const auto& c : fits.at("configurations")) {
    const json& pic = c.value("clog_picture", json());
    if (!pic.is_object()) continue;
    const std::string name = out + "/arch_" + c.at("folder").get<std::string>();
    for (const char* part : {"grains", "arch"}) {
      std::ostringstream csv;
      const std::vector<double> v = pic.at(part).get<std::vector<double>>();
      csv << "x,y,r\n";
      for (std::size_t k = 0; k + 2 < v.size(); k += 3) csv << v[k] << ',' << v[k + 1] << ',' << v[k + 2] << '\n';
      write_file_atomically(name + "_" + part + ".csv", csv.str());
    }
    const double D = c.at("outlet_width").get<double>(), e = c.value("outlet_center", 0.0);
    draw(name, std::string(kCommon) + "unset grid\nset size ratio -1\nset key off\nset xlabel 'x'\nset ylabel 'y'\n"
         "set title 'D = " + num(D) + ": the arch of the last clog of " + pic.at("member").get<std::string>() + "' noenhanced\n"
         "set arrow from " + num(e - 3 * D) + ", 0 to " + num(e - D / 2) + ", 0 nohead lw 3\nset arrow from " + num(e + D / 2) +
         ", 0 to " + num(e + 3 * D) + ", 0 nohead lw 3\nplot '" + name + "_grains.csv' using 1:2:3 with circles fc rgb '#bbbbbb' "
         "fs solid border lc rgb '#555555', '" + name + "_arch.csv' using 1:2:3 with circles fc rgb '#d62728' fs solid\n",
         "560,420");
    r.drawn.push_back(name);
  }
  draw(out + "/mean_size", std::string(kCommon) + "set key top left\nset logscale y\nset xlabel 'D'\nset ylabel '<s>'\n" + mean_plots + "\n",
       "640,460");
  r.drawn.push_back(out + "/mean_size");
  return r;
}

}  // namespace

PlotResult plot_results(const std::string& dir) {
  if (std::system("command -v gnuplot > /dev/null 2>&1") != 0)
    throw std::runtime_error("silo plot needs gnuplot (apt-get install gnuplot-nox)");
  const std::string out = dir + "/figures";
  if (fs::exists(dir + "/fits.json")) {
    const json fits = read_json_file(dir + "/fits.json");
    if (fits.value("kind", "") == "clogging") return plot_clogging(fits, out);
  }
  if (!fs::exists(dir + "/sweep.json") && fs::exists(dir + "/profile.csv")) return plot_run(dir, out);
  const json sweep = fs::exists(dir + "/sweep.json") ? read_json_file(dir + "/sweep.json") : json{{"configurations", json::array()}};
  const json fits = read_json_file(dir + "/fits.json");
  fs::create_directories(out);
  PlotResult r;
  const json& F = fits.at("fits");

  // Fig. 2 and 3: v_y and scaled v_y for e = 0 (with Eq. 7) and e = 13.
  for (double e : {0.0, 13.0}) {
    const auto cs = family(sweep, 'e', e, dir);
    const std::string name = "velocity_e" + num(e);
    if (cs.empty()) {
      r.skipped.push_back(name + ": no configuration with e = " + num(e));
      continue;
    }
    std::string fit;
    if (e == 0 && F.contains("eq7")) {
      const auto pub = published({"alpha1", "alpha2", "nu"});
      fit = eq7_of(param(F["eq7"], "alpha1"), param(F["eq7"], "alpha2"), param(F["eq7"], "nu")) +
            " with lines lw 2 lc rgb 'black' title 'Eq. (7)', " + eq7_of(pub[0], pub[1], pub[2]) + kPublished;
    }
    const std::string s = std::string(kCommon) + "set multiplot layout 1,2\nset xrange [-1.1:1.1]\nset xlabel 'x̂ = 2(x - e)/D'\n"
                          "set ylabel '-v_y'\nset title '(a) e = " + num(e) + "'\n" +
                          profile_plot(cs, dir, "-$3", "$4", "") + "set ylabel '-v_y / (gD)^{1/2}'\nset title '(b) scaled'\n" +
                          profile_plot(cs, dir, "-$3/sqrt(D_)", "$4/sqrt(D_)", fit) + "unset multiplot\n";
    draw(out + "/" + name, s, "1000,420");
    r.drawn.push_back(out + "/" + name);
  }

  // Fig. 5: s = 0, 1, 12, v_y and scaled with the Eq. (8) fits.
  {
    std::string s, bottom;
    int panels = 0;
    for (double sv : {0.0, 1.0, 12.0}) {
      const auto cs = family(sweep, 's', sv, dir);
      if (cs.empty()) continue;
      ++panels;
      s += "set ylabel '-v_y'\nset title 's = " + num(sv) + "'\n" + profile_plot(cs, dir, "-$3", "$4", "");
      std::string fit;
      const std::string key = "s=" + num(sv);
      if (F.contains("per_s") && F["per_s"].contains(key)) {
        const json& f = F["per_s"][key]["eq8"];
        fit = eq8_of({param(f, "alpha"), param(f, "beta"), param(f, "gamma"), param(f, "mu")}) +
              " with lines lw 2 lc rgb 'black' title 'Eq. (8)', " + eq8_of(published_eq8_at(sv)) + kPublished;
      }
      bottom += "set ylabel '-v_y / (gD)^{1/2}'\nset title 's = " + num(sv) + ", scaled'\n" +
                profile_plot(cs, dir, "-$3/sqrt(D_)", "$4/sqrt(D_)", fit);
    }
    if (panels == 0) r.skipped.push_back("velocity_s: no configuration with s = 0, 1 or 12");
    else {
      const std::string head = std::string(kCommon) + "set multiplot layout 2," + std::to_string(panels) +
                               "\nset xrange [-1.1:1.1]\nset xlabel 'x̄ = 2(x - e)/D'\n";
      draw(out + "/velocity_s", head + s + bottom + "unset multiplot\n", std::to_string(430 * panels) + ",800");
      r.drawn.push_back(out + "/velocity_s");
    }
  }

  // Figs. 6 and 10: alpha(s), mu(s), C(s), xi(s) with Eqs. (9), (10), (13), (14).
  if (F.contains("per_s") && !F["per_s"].empty()) {
    std::ostringstream data;
    data << "s,alpha,alpha_err,mu,mu_err,C,C_err,xi,xi_err\n";
    // Each panel's y range is the data's, so a fitted curve that runs off (a fit that did not
    // converge) cannot squash the points.
    std::map<std::string, std::pair<double, double>> span;
    for (const auto& [key, f] : F["per_s"].items()) {
      const double sv = std::stod(key.substr(2));
      auto pe = [&](const char* eq, const char* p) {
        const json& q = f[eq]["parameters"][p];
        const double v = q["value"].is_number() ? q["value"].get<double>() : NAN;
        const double e = q["error"].is_number() ? q["error"].get<double>() : NAN;
        const double ee = std::isfinite(e) ? e : 0;
        if (std::isfinite(v)) {
          auto [it, fresh] = span.try_emplace(p, v - ee, v + ee);
          it->second = {std::min(it->second.first, v - ee), std::max(it->second.second, v + ee)};
        }
        return num(v) + "," + num(e);
      };
      data << sv << ',' << pe("eq8", "alpha") << ',' << pe("eq8", "mu") << ',' << pe("eq12", "C") << ',' << pe("eq12", "xi") << '\n';
    }
    auto yrange = [&](const char* p) {
      if (!span.count(p)) return std::string("set autoscale y\n");
      const auto [lo, hi] = span[p];
      const double pad = 0.15 * std::max(hi - lo, 1e-3 * std::max(std::fabs(lo), std::fabs(hi)) + 1e-12);
      return "set yrange [" + num(lo - pad) + ":" + num(hi + pad) + "]\n";
    };
    write_file_atomically(out + "/parameters_of_s.csv", data.str());
    // Eqs. (9), (10), (13), (14) as gnuplot expressions of x = s, for a source of parameters
    // (ours from fits.json, or the published values).
    using Values = std::function<std::string(const char*)>;
    const std::map<std::string, std::function<std::string(const Values&)>> forms = {
        {"eq9", [](const Values& p) { return p("a") + "/(1+" + p("b") + "*x)*exp(-" + p("c") + "*x)"; }},
        {"eq10", [](const Values& p) { return p("nu") + "-" + p("A") + "*exp(-" + p("B") + "*x)"; }},
        {"eq13", [](const Values& p) { return "(x >= 1 ? " + p("c1") + "-" + p("d1") + "*x**" + p("lambda1") + " : 1/0)"; }},
        {"eq14", [](const Values& p) { return "(x >= 1 ? " + p("c2") + "-" + p("d2") + "*x**" + p("lambda2") + " : 1/0)"; }},
    };
    const Values published = [](const char* name) {
      for (const auto& v : published_values())
        if (v.name == name) return num(v.value);
      throw std::logic_error(std::string("no published ") + name);
    };
    auto curves = [&](const char* eq, const char* title) {
      std::string c = forms.at(eq)(published) + " lw 1 dt 2 lc rgb 'gray40' title 'published', ";
      if (!F.contains(eq)) return c + "1/0 notitle";
      const Values ours = [&](const char* name) {
        return num(std::string(name) == "nu" ? (F.contains("eq7") ? param(F["eq7"], "nu") : NAN) : param(F[eq], name));
      };
      return c + forms.at(eq)(ours) + " lw 2 lc rgb 'black' title '" + title + "'";
    };
    const std::string csv = "'" + out + "/parameters_of_s.csv' skip 1 using 1:";
    const std::string s = std::string(kCommon) + "set multiplot layout 2,2\nset xlabel 's'\nset xrange [-0.5:12.5]\n"
                          "set key outside bottom center horizontal\n" +
                          yrange("alpha") + "set ylabel 'α'\nplot " + csv + "2:3 with yerrorbars pt 7 title 'fits of Eq. (8)', " +
                          curves("eq9", "Eq. (9)") + "\n" +
                          yrange("mu") + "set ylabel 'μ'\nplot " + csv + "4:5 with yerrorbars pt 7 title 'fits of Eq. (8)', " +
                          curves("eq10", "Eq. (10)") + "\n" +
                          yrange("C") + "set ylabel 'C'\nplot " + csv + "6:7 with yerrorbars pt 7 title 'fits of Eq. (12)', " +
                          curves("eq13", "Eq. (13)") + "\n" +
                          yrange("xi") + "set ylabel 'ξ'\nplot " + csv + "8:9 with yerrorbars pt 7 title 'fits of Eq. (12)', " +
                          curves("eq14", "Eq. (14)") + "\nunset multiplot\n";
    draw(out + "/parameters_of_s", s, "1000,800");
    r.drawn.push_back(out + "/parameters_of_s");
  } else {
    r.skipped.push_back("parameters_of_s: no s family");
  }

  // Figs. 7 and 8: phi and phi / phi0 for e = 0, 13 and s = 0, 1, 12 (Eqs. 11, 12).
  {
    std::string s, bottom;
    int panels = 0;
    const double eta = F.contains("eq11") ? param(F["eq11"], "eta") : NAN;
    for (const auto& [by, v] : {std::pair{'e', 0.0}, {'e', 13.0}, {'s', 0.0}, {'s', 1.0}, {'s', 12.0}}) {
      const auto cs = family(sweep, by, v, dir);
      if (cs.empty()) continue;
      ++panels;
      const std::string label = std::string(1, by) + " = " + num(v);
      s += "set ylabel 'φ'\nset title '" + label + "'\n" + profile_plot(cs, dir, "$5", "$6", "");
      // phi0 of each configuration: the profile at its centre, from the analysis (phibar panels use the data's own centre).
      std::string fit;
      if (by == 'e' && v == 0 && std::isfinite(eta))
        fit = eq12_of(eta, 0) + " lw 2 lc rgb 'black' title 'Eq. (11)', " + eq12_of(published({"eta"})[0], 0) + kPublished;
      const std::string key = "s=" + num(v);
      if (by == 's' && F.contains("per_s") && F["per_s"].contains(key)) {
        const json& f = F["per_s"][key]["eq12"];
        const auto pub = published_eq12_at(v);
        fit = eq12_of(param(f, "xi"), param(f, "C")) + " lw 2 lc rgb 'black' title 'Eq. (12)', " + eq12_of(pub[0], pub[1]) + kPublished;
        if (std::isfinite(eta)) fit += ", " + eq12_of(eta, 0) + " lw 1 lc rgb 'red' title 'C = 0, ξ = η'";
      }
      bottom += "set ylabel 'φ / φ_0'\nset title '" + label + ", scaled'\n" +
                profile_plot(cs, dir, "$5/PHI0_", "$6/PHI0_", fit);
    }
    if (panels == 0) r.skipped.push_back("solid_fraction: no configuration with e = 0, 13 or s = 0, 1, 12");
    else {
      const std::string head = std::string(kCommon) + "set multiplot layout 2," + std::to_string(panels) +
                               "\nset xrange [-1.1:1.1]\nset xlabel 'x̂, x̄'\n";
      draw(out + "/solid_fraction", head + s + bottom + "unset multiplot\n", std::to_string(420 * panels) + ",750");
      r.drawn.push_back(out + "/solid_fraction");
    }
  }

  // Fig. 4: the velocity magnitude near the outlet with streamlines, up to y = 60.
  for (const auto& [D, by, v] : {std::tuple{9.0, 'e', 13.0}, {14.0, 'e', 13.0}, {9.0, 's', 0.0}}) {
    std::ostringstream f;
    f << 'D' << D << '_' << by << v;
    const std::string folder = f.str(), field = dir + "/" + folder + "/field.csv";
    const std::string name = "field_" + folder;
    if (!fs::exists(field)) {
      r.skipped.push_back(name + ": no " + field);
      continue;
    }
    write_file_atomically(out + "/" + name + "_streamlines.dat", streamlines(field));
    const std::string s = "set datafile separator ','\nset size ratio -1\nset xlabel 'x'\nset ylabel 'y'\n"
                          "set cblabel 'v = (v_x^2 + v_y^2)^{1/2}' offset 1.5,0\nset palette rgb 33,13,10\nset title 'D = " + num(D) + ", " +
                          by + " = " + num(v) + ": velocity magnitude and streamlines'\nplot '" + field +
                          "' skip 1 using 1:2:5 with image notitle, '" + out + "/" + name +
                          "_streamlines.dat' using 1:2 with lines lc rgb 'white' lw 1 notitle\n";
    draw(out + "/" + name, s, field_canvas(field));
    r.drawn.push_back(out + "/" + name);
  }

  // Fig. 1(b): the grains of one member coloured by speed.
  std::string snap;
  for (const char* f : {"D10_e0", "D9_e0"})
    if (fs::exists(dir + "/" + f + "/snapshot.csv")) {
      snap = f;
      break;
    }
  if (snap.empty())
    for (const auto& c : sweep.at("configurations"))
      if (fs::exists(dir + "/" + c.at("folder").get<std::string>() + "/snapshot.csv")) {
        snap = c.at("folder").get<std::string>();
        break;
      }
  if (snap.empty() && fs::exists(dir + "/snapshot.csv")) snap = ".";
  if (snap.empty()) {
    r.skipped.push_back("snapshot: no snapshot.csv");
  } else {
    const std::string s = "set datafile separator ','\nset size ratio -1\nset xlabel 'x'\nset ylabel 'y'\nunset key\n"
                          "set cblabel 'speed'\nset palette rgb 33,13,10\nset style fill solid noborder\nset title '" + snap +
                          ": member 0 at the end of sampling'\nplot '" + dir + "/" + snap +
                          "/snapshot.csv' skip 1 using 2:3:7:(sqrt($4**2+$5**2)) with circles lc palette\n";
    draw(out + "/snapshot", s, "600,1400");
    r.drawn.push_back(out + "/snapshot");
  }
  return r;
}

}  // namespace silo
