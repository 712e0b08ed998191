#include "src/sim/clogging.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

namespace silo {

nlohmann::json to_json(const Avalanche& a) {
  return {{"start", a.start}, {"duration", a.duration}, {"grains", a.grains}, {"pulses", a.pulses},
          {"arch", {{"grains", a.arch.grains}, {"span", a.arch.span}, {"apex", a.arch.apex}, {"xyr", a.arch.xyr}}}};
}

Avalanche avalanche_from_json(const nlohmann::json& j) {
  Avalanche a;
  a.start = j.at("start").get<double>(), a.duration = j.at("duration").get<double>();
  a.grains = j.at("grains").get<long>(), a.pulses = j.at("pulses").get<int>();
  const auto& arch = j.at("arch");
  a.arch.grains = arch.at("grains").get<std::vector<std::uint32_t>>();
  a.arch.span = arch.at("span").get<double>(), a.arch.apex = arch.at("apex").get<double>();
  a.arch.xyr = arch.value("xyr", std::vector<double>{});
  return a;
}

bool at_rest_near_outlet(const GrainState& st, const SiloGeometry& g, double rest_speed) {
  const double e = (g.outlet_left + g.outlet_right) / 2, D = g.outlet_right - g.outlet_left;
  long near = 0;
  for (std::size_t i = 0; i < st.size(); ++i) {
    if (std::fabs(st.x[i] - e) > D || st.y[i] <= 0 || st.y[i] > D) continue;
    ++near;
    if (st.vx[i] * st.vx[i] + st.vy[i] * st.vy[i] >= rest_speed * rest_speed) return false;
  }
  return near > 0;
}

Arch find_arch(const GrainState& st, const std::vector<ContactRecord>& contacts, const SiloGeometry& g, double height) {
  const double e = (g.outlet_left + g.outlet_right) / 2;
  std::uint32_t max_id = 0;
  for (std::size_t i = 0; i < st.size(); ++i) max_id = std::max(max_id, st.id[i]);
  constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
  std::vector<std::size_t> index(static_cast<std::size_t>(max_id) + 1, kNone);
  double r_max = 0;
  for (std::size_t i = 0; i < st.size(); ++i) index[st.id[i]] = i, r_max = std::max(r_max, st.radius[i]);
  const std::size_t n = st.size();
  auto low = [&](std::size_t i) { return st.y[i] < height; };
  // Each grain's wall contacts nearest the outlet on either side (x of the contact point), and
  // its neighbours through grain contacts.
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> left_anchor(n, -inf), right_anchor(n, inf);
  std::vector<std::vector<std::size_t>> neighbours(n);
  for (const ContactRecord& c : contacts) {
    const std::size_t i = c.grain <= max_id ? index[c.grain] : kNone;
    if (i == kNone || !low(i)) continue;
    if (c.wall >= 0) {
      const double x = st.x[i] + c.nx * st.radius[i];
      if (x < e) left_anchor[i] = std::max(left_anchor[i], x);
      else right_anchor[i] = std::min(right_anchor[i], x);
    } else if (c.partner >= 0 && static_cast<std::uint64_t>(c.partner) <= max_id) {
      const std::size_t j = index[static_cast<std::size_t>(c.partner)];
      if (j == kNone || !low(j)) continue;
      neighbours[i].push_back(j), neighbours[j].push_back(i);
    }
  }
  // Dijkstra from every left-anchored grain, a grain costing its height (shifted positive): the
  // chain reaching a right-anchored grain at the least summed height is the lowest bridge.
  std::vector<double> dist(n, inf);
  std::vector<std::size_t> from(n, kNone);
  using Item = std::pair<double, std::size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  auto cost = [&](std::size_t i) { return st.y[i] + r_max + 1; };
  for (std::size_t i = 0; i < n; ++i)
    if (left_anchor[i] > -inf) dist[i] = cost(i), queue.push({dist[i], i});
  std::size_t end = kNone;
  while (!queue.empty()) {
    const auto [d, i] = queue.top();
    queue.pop();
    if (d > dist[i]) continue;
    if (right_anchor[i] < inf) {
      end = i;
      break;
    }
    for (const std::size_t j : neighbours[i])
      if (d + cost(j) < dist[j]) dist[j] = d + cost(j), from[j] = i, queue.push({dist[j], j});
  }
  Arch arch;
  if (end == kNone) return arch;
  std::size_t start = end;
  for (std::size_t i = end; i != kNone; i = from[i]) {
    arch.grains.push_back(st.id[i]);
    arch.apex = std::max(arch.apex, st.y[i]);
    arch.xyr.insert(arch.xyr.begin(), {st.x[i], st.y[i], st.radius[i]});
    start = i;
  }
  std::reverse(arch.grains.begin(), arch.grains.end());
  arch.span = right_anchor[end] - left_anchor[start];
  return arch;
}

std::vector<double> grains_near_outlet(const GrainState& st, const SiloGeometry& g) {
  const double e = (g.outlet_left + g.outlet_right) / 2, D = g.outlet_right - g.outlet_left;
  std::vector<double> out;
  for (std::size_t i = 0; i < st.size(); ++i)
    if (std::fabs(st.x[i] - e) <= 3 * D && st.y[i] <= 3 * D && st.y[i] > -D) out.insert(out.end(), {st.x[i], st.y[i], st.radius[i]});
  return out;
}

bool in_pulse_region(const SiloGeometry& g, double height, double x, double y, double r) {
  return x >= g.outlet_left - 2 * r && x <= g.outlet_right + 2 * r && y <= height && y + r > 0;
}

long apply_pulse(GrainState& st, const SiloGeometry& g, double height, double speed) {
  long kicked = 0;
  for (std::size_t i = 0; i < st.size(); ++i)
    if (in_pulse_region(g, height, st.x[i], st.y[i], st.radius[i])) st.vy[i] += speed, ++kicked;
  return kicked;
}

}  // namespace silo
