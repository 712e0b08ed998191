#include "src/report/export.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "src/analysis/analysis.h"
#include "src/core/atomic_file.h"
#include "src/core/csv_numbers.h"
#include "src/sim/vtk_output.h"

namespace silo {
namespace {

namespace fs = std::filesystem;

std::string number(double v) {
  if (!std::isfinite(v)) return "nan";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

// field.csv (x,y,vx,vy,speed,phi,vy_stderr,phi_stderr,weight; x fastest) as a .vti.
std::string field_vti(const std::string& csv_path) {
  std::ifstream in(csv_path);
  if (!in) throw std::runtime_error(csv_path + ": cannot open");
  std::string line;
  std::getline(in, line);
  if (line != "x,y,vx,vy,speed,phi,vy_stderr,phi_stderr,weight") throw std::runtime_error(csv_path + ": not a field.csv");
  std::vector<std::array<double, 9>> rows;
  while (std::getline(in, line)) {
    std::array<double, 9> r;
    if (!read_csv_numbers(line, r.data(), 9)) throw std::runtime_error(csv_path + ": unreadable line: " + line);
    rows.push_back(r);
  }
  if (rows.size() < 2) throw std::runtime_error(csv_path + ": fewer than two bins");
  std::size_t nx = 1;
  while (nx < rows.size() && rows[nx][1] == rows[0][1]) ++nx;
  const std::size_t ny = rows.size() / nx;
  if (nx < 2 || nx * ny != rows.size()) throw std::runtime_error(csv_path + ": not a regular grid with x fastest");
  const double w = rows[1][0] - rows[0][0];
  CellArray velocity{"velocity", 3, {}}, speed{"speed", 1, {}}, phi{"solid_fraction", 1, {}}, vy_err{"vy_stderr", 1, {}},
      phi_err{"solid_fraction_stderr", 1, {}}, weight{"weight", 1, {}};
  for (const auto& r : rows) {
    velocity.values.insert(velocity.values.end(), {r[2], r[3], 0.0});
    speed.values.push_back(r[4]), phi.values.push_back(r[5]), vy_err.values.push_back(r[6]);
    phi_err.values.push_back(r[7]), weight.values.push_back(r[8]);
  }
  return image_data_vti(static_cast<int>(nx), static_cast<int>(ny), rows[0][0] - w / 2, rows[0][1] - w / 2, w,
                        {velocity, speed, phi, vy_err, phi_err, weight});
}

}  // namespace

const std::vector<std::string>& profile_export_columns() {
  static const std::vector<std::string> c{
      "configuration", "family", "D", "e", "s", "x", "xhat", "vy", "vy_stderr", "vbar", "vbar_stderr", "phi", "phi_stderr",
      "phi0", "phibar", "phibar_stderr", "samples", "in_velocity_fit", "in_solid_fraction_fit"};
  return c;
}

ExportResult export_results(const std::string& dir) {
  std::vector<std::string> missing;
  const std::vector<FamilyMember> members = read_results(dir, &missing);
  if (members.empty()) throw std::runtime_error(dir + ": no finished configuration to export");
  const fs::path out = fs::path(dir) / "export";
  fs::create_directories(out);
  ExportResult res;
  std::ostringstream csv;
  for (std::size_t k = 0; k < profile_export_columns().size(); ++k) csv << (k ? "," : "") << profile_export_columns()[k];
  csv << "\n";
  for (const auto& m : members) {
    const ConfigResult& c = m.result;
    const double scale = std::sqrt(c.gravity * c.D), phi0 = centre_solid_fraction(c);
    for (const auto& r : c.profile) {
      csv << c.label << "," << m.by << "," << number(c.D) << "," << number(c.e) << "," << number(c.s) << "," << number(r.x)
          << "," << number(2 * (r.x - c.e) / c.D) << "," << number(r.vy) << "," << number(r.vy_stderr) << ","
          << number(-r.vy / scale) << "," << number(r.vy_stderr / scale) << "," << number(r.phi) << ","
          << number(r.phi_stderr) << "," << number(phi0) << "," << number(r.phi / phi0) << ","
          << number(r.phi_stderr / phi0) << "," << number(r.samples) << "," << in_velocity_fit(c, r) << ","
          << in_solid_fraction_fit(c, r) << "\n";
      ++res.rows;
    }
    ++res.configurations;
    const fs::path folder = fs::exists(fs::path(dir) / "sweep.json") ? fs::path(dir) / c.label : fs::path(dir);
    if (fs::exists(folder / "field.csv")) {
      const std::string vti = (out / ("field_" + c.label + ".vti")).string();
      write_file_atomically(vti, field_vti((folder / "field.csv").string()));
      res.fields.push_back(vti);
    }
  }
  res.profiles = (out / "profiles.csv").string();
  write_file_atomically(res.profiles, csv.str());
  return res;
}

}  // namespace silo
