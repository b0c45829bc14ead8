// A MAPF result file's page data (view_data.hpp): the map's blocked cells as static obstacles (through
// every layer, as the runtime extrudes them), the agents' goals as destinations, one tick per timestep,
// and as collisions the vertex conflicts and swaps the judge (`swarmgrid validate`) reports.
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "swarmgrid/runtime/movingai.hpp"
#include "view_data.hpp"

namespace swarmgrid::app {

using runtime::MapfCell;
using runtime::to_string;

PageData mapf_page_data(const ViewOptions& o, std::uint64_t fixed_bytes) {
  std::ifstream in(o.recording);
  if (!in) throw std::runtime_error(o.recording + ": cannot read the result file");
  const runtime::MapfResultFile r = runtime::read_mapf_result(in, o.recording);
  const runtime::GridMap2D map = runtime::mapf_result_map(r, o.recording, o.map);
  if (r.steps.empty()) throw std::runtime_error(o.recording + ": the solution has no timestep");
  std::int64_t layers = 1;
  for (std::size_t t = 0; t < r.steps.size(); ++t) {
    if (r.steps[t].size() != r.agents) {
      throw std::runtime_error(o.recording + ":" + std::to_string(r.step_line[t]) + ": " + std::to_string(r.steps[t].size()) + " positions for " +
                               std::to_string(r.agents) + " agents");
    }
    for (const MapfCell& c : r.steps[t]) {
      if (c[0] < 0 || c[1] < 0 || c[2] < 0 || c[0] >= map.width || c[1] >= map.height || c[2] >= 1 << 16) {
        throw std::runtime_error(o.recording + ":" + std::to_string(r.step_line[t]) + ": " + to_string(c) + " is outside the " + std::to_string(map.width) +
                                 " x " + std::to_string(map.height) + " map " + map.name);
      }
      layers = std::max(layers, c[2] + 1);
    }
  }
  if (r.goals.size() != r.agents) throw std::runtime_error(o.recording + ":" + std::to_string(r.field_line.at("goals")) + ": " + std::to_string(r.goals.size()) + " goals for " + std::to_string(r.agents) + " agents");
  const Box box = kept_box({map.width, map.height, layers}, o.region);

  PageData d;
  d.name = r.fields.at("solver") + " on " + map.name;
  d.version = 2;  // states (at goal, waiting, moving), no held cells
  for (std::size_t k = 0; k < 3; ++k) d.zone[k] = box.hi[k] - box.lo[k] + 1;
  d.drones = r.agents;
  // The blocked cells, through every layer kept, bounded before they are written (a result of many
  // layers on a large map is refused as a recording of as many entities would be).
  PageBudget budget(o.recording, fixed_bytes);
  std::uint64_t blocked = 0;
  for (std::int64_t y = box.lo[1]; y <= box.hi[1]; ++y) {
    for (std::int64_t x = box.lo[0]; x <= box.hi[0]; ++x) blocked += map.is_blocked(static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(y)) ? 1u : 0u;
  }
  const auto kept_layers = static_cast<std::uint64_t>(box.hi[2] - box.lo[2] + 1);
  const std::uint64_t statics_count = blocked * kept_layers;
  if (statics_count > kMaxEntityTicks || 12 * statics_count > kMaxPageBytes) {
    throw std::runtime_error(o.recording + ": the map's " + std::to_string(blocked) + " blocked cells through " + std::to_string(kept_layers) +
                             " layers would exceed " + std::to_string(kMaxPageBytes >> 20) + " MB: keep a box of the zone with --region x0,y0,z0,x1,y1,z1");
  }
  budget.add(statics_count, 12 * statics_count, r.field_line.at("map_file"));
  std::ostringstream statics, dest;
  bool first = true;
  for (std::int64_t z = box.lo[2]; z <= box.hi[2]; ++z) {
    for (std::int64_t y = box.lo[1]; y <= box.hi[1]; ++y) {
      for (std::int64_t x = box.lo[0]; x <= box.hi[0]; ++x) {
        if (!map.is_blocked(static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(y))) continue;
        statics << (first ? "" : ",");
        box.write(statics, x, y, z);
        first = false;
      }
    }
  }
  for (std::size_t a = 0; a < r.agents; ++a) {
    dest << (a ? "," : "");
    const MapfCell& g = r.goals[a];
    box.write(dest, g[0], g[1], g[2]);
  }
  d.statics = statics.str();
  d.destinations = dest.str();
  budget.add(0, d.destinations.size(), r.field_line.at("goals"));

  for (std::size_t t = 0; t < r.steps.size(); t += o.every) {
    const std::vector<MapfCell>& now = r.steps[t];
    std::ostringstream p;
    std::string states(r.agents, 'f');
    std::map<MapfCell, std::size_t> at;
    for (std::size_t a = 0; a < r.agents; ++a) {
      const MapfCell& c = now[a];
      p << (a ? "," : "");
      if (box.contains(c[0], c[1], c[2])) {
        box.write(p, c[0], c[1], c[2]);
      } else {
        p << "-1,-1,-1";
      }
      states[a] = c == r.goals[a] ? 'a' : t > 0 && r.steps[t - 1][a] == c ? 'h' : 'f';
      // The judge's conflicts, marked where they happen: two agents in one cell, two agents swapping.
      if (const auto [it, fresh] = at.emplace(c, a); !fresh && box.contains(c[0], c[1], c[2])) {
        d.events.push_back({static_cast<std::int64_t>(t), true, c[0] - box.lo[0], c[1] - box.lo[1], c[2] - box.lo[2],
                            "agents " + std::to_string(it->second) + " and " + std::to_string(a) + " both at " + to_string(c)});
      }
    }
    if (t > 0) {
      const std::vector<MapfCell>& before = r.steps[t - 1];
      for (std::size_t a = 0; a < r.agents; ++a) {
        if (now[a] == before[a]) continue;
        const auto it = at.find(before[a]);
        if (it == at.end() || it->second <= a || before[it->second] != now[a] || !box.contains(now[a][0], now[a][1], now[a][2])) continue;
        d.events.push_back({static_cast<std::int64_t>(t), true, now[a][0] - box.lo[0], now[a][1] - box.lo[1], now[a][2] - box.lo[2],
                            "agents " + std::to_string(a) + " and " + std::to_string(it->second) + " swap " + to_string(before[a]) + " and " + to_string(now[a])});
      }
    }
    d.ticks.push_back(std::to_string(t));
    d.pos.push_back(p.str());
    d.states.push_back(std::move(states));
    d.held.emplace_back();
    d.birds.emplace_back();
    budget.add(r.agents, d.pos.back().size() + d.states.back().size() + 16, r.step_line[t]);
  }
  return d;
}

}  // namespace swarmgrid::app
