// The run's metrics from the tick loop's tallies, the approach's own counts and the auditor (metrics.hpp).
#include "swarmgrid/runtime/metrics.hpp"

#include <algorithm>
#include <optional>
#include <stdexcept>

namespace swarmgrid::runtime {

void finish_metrics(RunMetrics& m, const Scenario& s, const std::vector<DroneTally>& tallies, const std::vector<OwnCounts>& own,
                    const std::vector<std::int64_t>& arrived_at, const std::vector<bool>& flying, const Auditor& auditor,
                    std::uint32_t ticks) {
  const std::size_t n = tallies.size();
  if (!own.empty() && own.size() != n) throw std::logic_error("an approach's own counts must cover every drone or none");
  m.scenario = s.name;
  m.seed = s.seed;
  m.drones = static_cast<std::uint32_t>(n);
  m.ticks = ticks;
  double moves = 0, lb = 0;
  std::optional<StaticMap> map;  // built for the first drone that arrived (none in lifelong flight)
  for (std::size_t i = 0; i < n; ++i) {
    m.ahc += static_cast<double>(tallies[i].hovers);
    // Without the approach's own counts: no backtracking, and a hover away from the destination is the only
    // avoidance the loop can see.
    m.abc += own.empty() ? 0.0 : static_cast<double>(own[i].backtrack_episodes);
    m.cat_ticks += static_cast<double>(own.empty() ? tallies[i].hovers : own[i].avoidance_ticks);
    if (arrived_at[i] < 0 || !flying[i]) continue;
    ++m.arrived;
    moves += static_cast<double>(tallies[i].moves);
    m.llr = std::max<std::uint64_t>(m.llr, tallies[i].moves);
    if (!map) map.emplace(s);
    const auto shortest = static_cast<std::uint64_t>(map->shortest_path_length(s.starts[i], s.destinations[i]));
    lb += static_cast<double>(shortest);
    m.lb_llr = std::max(m.lb_llr, shortest);
    m.makespan = std::max(m.makespan, static_cast<std::uint32_t>(arrived_at[i]));
  }
  m.completion = n ? static_cast<double>(m.arrived) / static_cast<double>(n) : 0;
  m.completion_alive = n > m.failed ? static_cast<double>(m.arrived) / static_cast<double>(n - m.failed) : 0;
  if (m.arrived) {
    m.arl = moves / m.arrived;
    m.lb_arl = lb / m.arrived;
  }
  m.ahc /= static_cast<double>(n);
  m.abc /= static_cast<double>(n);
  m.cat_ticks /= static_cast<double>(n);
  m.cat_ms = m.cat_ticks * static_cast<double>(s.tick_ms);
  const CollisionCounts& c = auditor.collisions();
  m.u2uc = c.u2uc;
  m.soc = c.soc;
  m.moc = c.moc;
  m.nc = c.total();
  m.u2ud = auditor.u2ud();
  m.sod = auditor.sod();
  m.mod = auditor.mod();
  m.lock_violations = auditor.lock_violations();
}

}  // namespace swarmgrid::runtime
