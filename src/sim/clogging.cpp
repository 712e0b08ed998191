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
  if (near > 0) return true;
  for (std::size_t i = 0; i < st.size(); ++i)
    if (st.y[i] > 0 && st.vx[i] * st.vx[i] + st.vy[i] * st.vy[i] >= rest_speed * rest_speed) return false;
  return std::any_of(st.y.begin(), st.y.end(), [](double y) { return y > 0; });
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
  // The obstacles are the last walls of the open silo (SiloGeometry::walls).
  const long first_obstacle = static_cast<long>(g.walls(false).size() - g.obstacles.size());
  // Each grain's wall contacts nearest the outlet on either side (x of the contact point), whether
  // it leans on an obstacle, and its neighbours through grain contacts.
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> left_anchor(n, -inf), right_anchor(n, inf);
  std::vector<char> on_obstacle(n, 0);
  std::vector<std::vector<std::size_t>> neighbours(n);
  for (const ContactRecord& c : contacts) {
    const std::size_t i = c.grain <= max_id ? index[c.grain] : kNone;
    if (i == kNone || !low(i)) continue;
    if (c.wall >= first_obstacle && !g.obstacles.empty()) {
      on_obstacle[i] = 1;
    } else if (c.wall >= 0) {
      const double x = st.x[i] + c.nx * st.radius[i];
      if (x < e) left_anchor[i] = std::max(left_anchor[i], x);
      else right_anchor[i] = std::min(right_anchor[i], x);
    } else if (c.partner >= 0 && static_cast<std::uint64_t>(c.partner) <= max_id) {
      const std::size_t j = index[static_cast<std::size_t>(c.partner)];
      if (j == kNone || !low(j)) continue;
      neighbours[i].push_back(j), neighbours[j].push_back(i);
    }
  }
  // Dijkstra from every source grain, a grain costing its height (shifted positive): the chain
  // reaching a target grain at the least summed height is the lowest; from its end to its start.
  auto cost = [&](std::size_t i) { return st.y[i] + r_max + 1; };
  auto lowest_chain = [&](auto is_source, auto is_target) {
    std::vector<double> dist(n, inf);
    std::vector<std::size_t> from(n, kNone);
    using Item = std::pair<double, std::size_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
    for (std::size_t i = 0; i < n; ++i)
      if (is_source(i)) dist[i] = cost(i), queue.push({dist[i], i});
    std::vector<std::size_t> chain;
    while (!queue.empty()) {
      const auto [d, i] = queue.top();
      queue.pop();
      if (d > dist[i]) continue;
      if (is_target(i)) {
        for (std::size_t k = i; k != kNone; k = from[k]) chain.push_back(k);
        break;
      }
      for (const std::size_t j : neighbours[i])
        if (d + cost(j) < dist[j]) dist[j] = d + cost(j), from[j] = i, queue.push({dist[j], j});
    }
    return chain;
  };
  auto left = [&](std::size_t i) { return left_anchor[i] > -inf; };
  auto right = [&](std::size_t i) { return right_anchor[i] < inf; };
  auto obstacle = [&](std::size_t i) { return on_obstacle[i] != 0; };
  // One arch from side to side; or, over an obstacle, one on each side of it, corner to obstacle.
  std::vector<std::size_t> chain = lowest_chain(left, right);  // right end first
  if (chain.empty() && !g.obstacles.empty()) {
    const std::vector<std::size_t> to_obstacle = lowest_chain(left, obstacle), from_obstacle = lowest_chain(obstacle, right);
    if (!to_obstacle.empty() && !from_obstacle.empty()) {
      chain = from_obstacle;
      chain.insert(chain.end(), to_obstacle.begin(), to_obstacle.end());
    }
  }
  Arch arch;
  if (chain.empty()) return arch;
  for (const std::size_t i : chain) {
    arch.grains.push_back(st.id[i]);
    arch.apex = std::max(arch.apex, st.y[i]);
    arch.xyr.insert(arch.xyr.begin(), {st.x[i], st.y[i], st.radius[i]});
  }
  std::reverse(arch.grains.begin(), arch.grains.end());
  arch.span = right_anchor[chain.front()] - left_anchor[chain.back()];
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
