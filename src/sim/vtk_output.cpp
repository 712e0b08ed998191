#include "src/sim/vtk_output.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "src/core/atomic_file.h"

namespace silo {
namespace {

// Raw appended data: each array is a UInt64 byte count followed by its bytes.
class Appended {
 public:
  template <class T>
  std::size_t add(const std::vector<T>& v) {
    const std::size_t offset = bytes_.size();
    const std::uint64_t n = v.size() * sizeof(T);
    bytes_.append(reinterpret_cast<const char*>(&n), sizeof n);
    bytes_.append(reinterpret_cast<const char*>(v.data()), n);
    return offset;
  }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

std::string header(const char* type) {
  return std::string("<?xml version=\"1.0\"?>\n<VTKFile type=\"") + type +
         "\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n";
}

std::string array(const char* type, const char* name, int components, std::size_t offset) {
  std::ostringstream o;
  o << "        <DataArray type=\"" << type << "\" Name=\"" << name << "\" NumberOfComponents=\"" << components
    << "\" format=\"appended\" offset=\"" << offset << "\"/>\n";
  return o.str();
}

std::string time_field(double t) {
  std::ostringstream o;
  o.precision(17);
  o << "    <FieldData>\n      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">" << t
    << "</DataArray>\n    </FieldData>\n";
  return o.str();
}

std::string finish(const std::string& xml, const Appended& data) {
  return xml + "  <AppendedData encoding=\"raw\">\n   _" + data.bytes() + "\n  </AppendedData>\n</VTKFile>\n";
}

std::string numbered(const char* prefix, long step, const char* ext) {
  char name[64];
  std::snprintf(name, sizeof name, "%s_%09ld%s", prefix, step, ext);
  return name;
}

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::ostringstream buf;
  buf << in.rdbuf();
  return buf.str();
}

}  // namespace

VtkDump::VtkDump(std::string dir, double field_width, double field_bottom, double field_top)
    : dir_(std::move(dir)), w_(field_width), y0_(field_bottom), y1_(field_top) {}

void VtkDump::write_walls(const std::vector<WallSegment>& walls, const std::vector<WallSegment>& openings, double top) {
  std::vector<double> pts;
  std::vector<std::int64_t> conn, offsets;
  std::vector<std::int32_t> kind;
  x0_ = 1e300, x1_ = -1e300;
  // A segment is a line; a disc (a rough base's grain, an obstacle) its circle, a closed polyline;
  // a thick plate its outline, two half circles joined.
  auto add = [&](const WallSegment& s, int k) {
    std::vector<Vec2> line = {s.a, s.b};
    constexpr int kSides = 32;
    if (s.radius > 0 && s.a.x == s.b.x && s.a.y == s.b.y) {
      line.clear();
      for (int j = 0; j <= kSides; ++j) {
        const double phi = 2 * std::numbers::pi * (j % kSides) / kSides;
        line.push_back({s.a.x + s.radius * std::cos(phi), s.a.y + s.radius * std::sin(phi)});
      }
    } else if (s.radius > 0) {
      line.clear();
      const double along = std::atan2(s.b.y - s.a.y, s.b.x - s.a.x);
      for (const auto& [end, start] : {std::pair{s.b, along - std::numbers::pi / 2}, std::pair{s.a, along + std::numbers::pi / 2}})
        for (int j = 0; j <= kSides / 2; ++j) {
          const double phi = start + std::numbers::pi * j / (kSides / 2);
          line.push_back({end.x + s.radius * std::cos(phi), end.y + s.radius * std::sin(phi)});
        }
      line.push_back(line.front());
    }
    for (const Vec2& p : line) {
      pts.insert(pts.end(), {p.x, std::min(p.y, top), 0.0});
      conn.push_back(static_cast<std::int64_t>(conn.size()));
    }
    offsets.push_back(static_cast<std::int64_t>(conn.size()));
    kind.push_back(k);
  };
  for (const auto& s : walls) {
    add(s, 0);
    x0_ = std::min({x0_, s.a.x, s.b.x}), x1_ = std::max({x1_, s.a.x, s.b.x});
  }
  for (const auto& s : openings) add(s, 1);
  Appended data;
  std::ostringstream xml;
  xml << header("PolyData") << "  <PolyData>\n    <Piece NumberOfPoints=\"" << pts.size() / 3
      << "\" NumberOfVerts=\"0\" NumberOfLines=\"" << kind.size() << "\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n";
  xml << "      <CellData Scalars=\"kind\">\n" << array("Int32", "kind", 1, data.add(kind)) << "      </CellData>\n";
  xml << "      <Points>\n" << array("Float64", "points", 3, data.add(pts)) << "      </Points>\n";
  xml << "      <Lines>\n" << array("Int64", "connectivity", 1, data.add(conn)) << array("Int64", "offsets", 1, data.add(offsets))
      << "      </Lines>\n    </Piece>\n  </PolyData>\n";
  write_file_atomically((std::filesystem::path(dir_) / "walls.vtp").string(), finish(xml.str(), data));
}

void VtkDump::write(long step, double time, const GrainState& s, const std::vector<ContactRecord>& contacts) {
  const std::size_t n = s.size();
  std::map<std::uint32_t, std::int32_t> per_grain;
  for (const auto& c : contacts) {
    ++per_grain[c.grain];
    if (c.partner >= 0) ++per_grain[static_cast<std::uint32_t>(c.partner)];
  }
  std::vector<double> pts(3 * n), vel(3 * n);
  std::vector<std::int32_t> count(n);
  std::vector<std::int64_t> id(n), conn(n), offsets(n);
  for (std::size_t i = 0; i < n; ++i) {
    pts[3 * i] = s.x[i], pts[3 * i + 1] = s.y[i], pts[3 * i + 2] = 0;
    vel[3 * i] = s.vx[i], vel[3 * i + 1] = s.vy[i], vel[3 * i + 2] = 0;
    const auto it = per_grain.find(s.id[i]);
    count[i] = it == per_grain.end() ? 0 : it->second;
    id[i] = s.id[i];
    conn[i] = static_cast<std::int64_t>(i), offsets[i] = static_cast<std::int64_t>(i + 1);
  }
  {
    Appended data;
    std::ostringstream xml;
    xml << header("PolyData") << "  <PolyData>\n" << time_field(time) << "    <Piece NumberOfPoints=\"" << n
        << "\" NumberOfVerts=\"" << n << "\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n";
    xml << "      <PointData Scalars=\"radius\" Vectors=\"velocity\">\n" << array("Float64", "radius", 1, data.add(s.radius))
        << array("Float64", "velocity", 3, data.add(vel)) << array("Float64", "angular_velocity", 1, data.add(s.omega))
        << array("Int32", "contacts", 1, data.add(count)) << array("Int64", "id", 1, data.add(id)) << "      </PointData>\n";
    xml << "      <Points>\n" << array("Float64", "points", 3, data.add(pts)) << "      </Points>\n";
    xml << "      <Verts>\n" << array("Int64", "connectivity", 1, data.add(conn)) << array("Int64", "offsets", 1, data.add(offsets))
        << "      </Verts>\n    </Piece>\n  </PolyData>\n";
    write_file_atomically((std::filesystem::path(dir_) / numbered("grains", step, ".vtp")).string(), finish(xml.str(), data));
  }
  {  // Heaviside coarse-graining: a grain belongs to the cell holding its centre (paper Eq. 5-6).
    const int nx = std::max(1, static_cast<int>(std::ceil((x1_ - x0_) / w_ - 1e-9)));
    const int ny = std::max(1, static_cast<int>(std::ceil((y1_ - y0_) / w_ - 1e-9)));
    std::vector<double> phi(static_cast<std::size_t>(nx * ny)), v(3 * phi.size());
    std::vector<std::int32_t> grains(phi.size());
    for (std::size_t i = 0; i < n; ++i) {
      const int cx = static_cast<int>(std::floor((s.x[i] - x0_) / w_)), cy = static_cast<int>(std::floor((s.y[i] - y0_) / w_));
      if (cx < 0 || cx >= nx || cy < 0 || cy >= ny) continue;
      const std::size_t c = static_cast<std::size_t>(cy * nx + cx);
      phi[c] += std::numbers::pi * s.radius[i] * s.radius[i] / (w_ * w_);
      v[3 * c] += s.vx[i], v[3 * c + 1] += s.vy[i];
      ++grains[c];
    }
    for (std::size_t c = 0; c < phi.size(); ++c)
      if (grains[c] > 0) v[3 * c] /= grains[c], v[3 * c + 1] /= grains[c];
    Appended data;
    std::ostringstream xml;
    xml.precision(17);
    xml << header("ImageData") << "  <ImageData WholeExtent=\"0 " << nx << " 0 " << ny << " 0 0\" Origin=\"" << x0_ << " "
        << y0_ << " 0\" Spacing=\"" << w_ << " " << w_ << " 1\">\n"
        << time_field(time) << "    <Piece Extent=\"0 " << nx << " 0 " << ny << " 0 0\">\n"
        << "      <CellData Scalars=\"solid_fraction\" Vectors=\"velocity\">\n"
        << array("Float64", "solid_fraction", 1, data.add(phi)) << array("Float64", "velocity", 3, data.add(v))
        << array("Int32", "grains", 1, data.add(grains)) << "      </CellData>\n    </Piece>\n  </ImageData>\n";
    write_file_atomically((std::filesystem::path(dir_) / numbered("fields", step, ".vti")).string(), finish(xml.str(), data));
  }
  steps_.push_back(step);
  times_.push_back(time);
  write_index("grains.pvd", "grains");
  write_index("fields.pvd", "fields");
}

void VtkDump::write_index(const std::string& name, const std::string& prefix) const {
  std::ostringstream o;
  o.precision(17);
  o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n";
  for (std::size_t k = 0; k < steps_.size(); ++k)
    o << "    <DataSet timestep=\"" << times_[k] << "\" group=\"\" part=\"0\" file=\""
      << numbered(prefix.c_str(), steps_[k], prefix == "grains" ? ".vtp" : ".vti") << "\"/>\n";
  o << "  </Collection>\n</VTKFile>\n";
  write_file_atomically((std::filesystem::path(dir_) / name).string(), o.str());
}

void VtkDump::adopt_existing(long up_to) {
  steps_.clear(), times_.clear();
  if (!std::filesystem::exists(std::filesystem::path(dir_) / "grains.pvd")) return;
  for (const auto& [t, file] : read_dump_index(dir_)) {
    const long step = std::stol(file.substr(std::strlen("grains_"), 9));
    if (step > up_to) break;
    times_.push_back(t);
    steps_.push_back(step);
  }
}

std::string image_data_vti(int nx, int ny, double x0, double y0, double spacing, const std::vector<CellArray>& arrays) {
  Appended data;
  std::ostringstream xml;
  xml.precision(17);
  xml << header("ImageData") << "  <ImageData WholeExtent=\"0 " << nx << " 0 " << ny << " 0 0\" Origin=\"" << x0 << " " << y0
      << " 0\" Spacing=\"" << spacing << " " << spacing << " 1\">\n"
      << "    <Piece Extent=\"0 " << nx << " 0 " << ny << " 0 0\">\n      <CellData>\n";
  for (const auto& a : arrays) {
    if (a.values.size() != static_cast<std::size_t>(a.components) * nx * ny)
      throw std::logic_error("image_data_vti: array " + a.name + " does not fit the grid");
    xml << array("Float64", a.name.c_str(), a.components, data.add(a.values));
  }
  xml << "      </CellData>\n    </Piece>\n  </ImageData>\n";
  return finish(xml.str(), data);
}

std::vector<std::pair<double, std::string>> read_dump_index(const std::string& dir) {
  const std::string text = read_all((std::filesystem::path(dir) / "grains.pvd").string());
  std::vector<std::pair<double, std::string>> out;
  for (std::size_t pos = 0; (pos = text.find("<DataSet timestep=\"", pos)) != std::string::npos;) {
    pos += std::strlen("<DataSet timestep=\"");
    const double t = std::stod(text.substr(pos));
    const auto f = text.find("file=\"", pos) + 6;
    out.emplace_back(t, text.substr(f, text.find('"', f) - f));
  }
  return out;
}

namespace {

// The bytes of a named appended array of a file this writer made.
template <class T>
std::vector<T> appended_array(const std::string& text, const std::string& name, const std::string& path) {
  const auto at = text.find("Name=\"" + name + "\"");
  if (at == std::string::npos) throw std::runtime_error(path + ": no array " + name);
  const auto off = text.find("offset=\"", at) + 8;
  const std::size_t offset = std::stoul(text.substr(off));
  const auto start = text.find("<AppendedData encoding=\"raw\">");
  const std::size_t base = text.find('_', start) + 1 + offset;
  std::uint64_t bytes;
  std::memcpy(&bytes, text.data() + base, sizeof bytes);
  std::vector<T> v(bytes / sizeof(T));
  std::memcpy(v.data(), text.data() + base + sizeof bytes, bytes);
  return v;
}

}  // namespace

DumpFrame read_dump_frame(const std::string& path) {
  const std::string text = read_all(path);
  DumpFrame f;
  const auto tv = text.find("Name=\"TimeValue\"");
  f.time = std::stod(text.substr(text.find('>', tv) + 1));
  const auto pts = appended_array<double>(text, "points", path), vel = appended_array<double>(text, "velocity", path);
  f.radius = appended_array<double>(text, "radius", path);
  for (std::size_t i = 0; i < f.radius.size(); ++i) {
    f.x.push_back(pts[3 * i]), f.y.push_back(pts[3 * i + 1]);
    f.speed.push_back(std::hypot(vel[3 * i], vel[3 * i + 1]));
  }
  return f;
}

std::vector<WallSegment> read_dump_walls(const std::string& dir) {
  const std::string path = (std::filesystem::path(dir) / "walls.vtp").string();
  const std::string text = read_all(path);
  const auto pts = appended_array<double>(text, "points", path);
  const auto kind = appended_array<std::int32_t>(text, "kind", path);
  const auto offsets = appended_array<std::int64_t>(text, "offsets", path);
  // Each line's points run from the previous line's end offset to its own (a circle: many).
  std::vector<WallSegment> walls;
  for (std::size_t k = 0, begin = 0; k < kind.size() && k < offsets.size(); begin = static_cast<std::size_t>(offsets[k]), ++k)
    for (std::size_t p = begin; kind[k] == 0 && p + 1 < static_cast<std::size_t>(offsets[k]); ++p)
      walls.push_back({{pts[3 * p], pts[3 * p + 1]}, {pts[3 * p + 3], pts[3 * p + 4]}});
  return walls;
}

}  // namespace silo
