#include "swarmgrid/runtime/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <thread>

#include "swarmgrid/baselines/pibt.hpp"
#include "swarmgrid/runtime/auditor.hpp"
#include "swarmgrid/runtime/swarm.hpp"
#include "swarmgrid/runtime/world.hpp"



namespace swarmgrid::runtime {

const char* to_string(RunMode m) noexcept { return m == RunMode::concurrent ? "concurrent" : "deterministic"; }

namespace {

void write_trajectory(std::ostream& out, std::uint32_t tick, const std::vector<Cell>& drones,
                      const std::vector<bool>& flying, const World& world) {
  out << "{\"tick\":" << tick << ",\"drones\":[";
  for (std::size_t d = 0; d < drones.size(); ++d) {
    if (d) out << ',';
    if (flying[d]) {
      out << '[' << drones[d].x << ',' << drones[d].y << ',' << drones[d].z << ']';
    } else {
      out << "null";
    }
  }
  out << "],\"birds\":[";
  for (std::size_t b = 0; b < world.birds().size(); ++b) {
    const Bird& bird = world.birds()[b];
    if (b) out << ',';
    out << "{\"id\":" << bird.name << ",\"at\":[" << bird.position.x << ',' << bird.position.y << ',' << bird.position.z << "]}";
  }
  out << "]}\n";
}

struct DroneTally {
  std::uint64_t moves = 0, hovers = 0, backtrack_episodes = 0, avoidance_ticks = 0;
};

// The metrics every approach reports, from its drones' tallies and the auditor (DESIGN.md "Metrics").
void finish_metrics(RunMetrics& m, const Scenario& s, const std::vector<DroneTally>& tallies,
                    const std::vector<std::int64_t>& arrived_at, const std::vector<bool>& flying, const Auditor& auditor,
                    std::uint32_t ticks) {
  const std::size_t n = tallies.size();
  m.scenario = s.name;
  m.seed = s.seed;
  m.drones = static_cast<std::uint32_t>(n);
  m.ticks = ticks;
  double moves = 0, lb = 0;
  for (std::size_t i = 0; i < n; ++i) {
    m.ahc += static_cast<double>(tallies[i].hovers);
    m.abc += static_cast<double>(tallies[i].backtrack_episodes);
    m.cat_ticks += static_cast<double>(tallies[i].avoidance_ticks);
    if (arrived_at[i] < 0 || !flying[i]) continue;
    ++m.arrived;
    moves += static_cast<double>(tallies[i].moves);
    m.llr = std::max<std::uint64_t>(m.llr, tallies[i].moves);
    const auto shortest = static_cast<std::uint64_t>(shortest_path_length(s, s.starts[i], s.destinations[i]));
    lb += static_cast<double>(shortest);
    m.lb_llr = std::max(m.lb_llr, shortest);
    m.makespan = std::max(m.makespan, static_cast<std::uint32_t>(arrived_at[i]));
  }
  m.completion = n ? static_cast<double>(m.arrived) / static_cast<double>(n) : 0;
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

}  // namespace

RunMetrics run_proposed(const Scenario& s, const RunConfig& config) {
  const auto started = std::chrono::steady_clock::now();
  World world(s);
  SwarmConfig sc;
  sc.x = s.x;
  sc.y = s.y;
  sc.z = s.z;
  sc.margin = s.sensing_range;  // arriving birds wait outside the zone, within sensing range
  sc.tick_ms = s.tick_ms;
  sc.navigation = s.navigation;
  sc.navigation.use_hazards = config.hazards;
  sc.navigation.use_locks = config.locks;
  sc.mode = config.mode;
  sc.threads = std::max(1u, config.threads);
  sc.seed = s.seed;
  Swarm swarm(sc);  // the simulator is one client of the embedding API
  Auditor auditor(s, world);

  const std::size_t n = s.starts.size();
  std::vector<Cell> positions(n), before(n);
  std::vector<bool> flying(n, true);
  std::vector<std::int64_t> arrived_at(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    try {
      swarm.add_drone(s.starts[i], s.destinations[i]);
    } catch (const lockgrid::ProtocolError&) {
      throw ScenarioError(s.name + ": drones[" + std::to_string(i) + "].start is held at takeoff");
    }
    positions[i] = s.starts[i];
    if (positions[i] == s.destinations[i]) arrived_at[i] = 0;
  }
  auto producer = swarm.events().make_producer();
  std::vector<cep::Event> events;
  RunMetrics m;
  std::uint32_t tick = 0;
  auto crash = [&](const std::vector<std::size_t>& who) {
    for (std::size_t d : who) {
      if (!flying[d]) continue;
      flying[d] = false;
      swarm.remove_drone(static_cast<lockgrid::DroneId>(d));  // a crashed drone leaves the mission
    }
  };
  auto done = [&] {
    for (std::size_t i = 0; i < n; ++i) {
      if (flying[i] && arrived_at[i] < 0) return false;
    }
    return true;
  };

  std::chrono::steady_clock::duration waited{0};
  for (; tick < s.max_ticks && !done(); ++tick) {
    if (config.real_time) {
      // The clock: tick t starts t * tick_ms after the run began.
      const auto due = started + std::chrono::milliseconds(static_cast<std::int64_t>(tick) * s.tick_ms) + waited;
      const auto now = std::chrono::steady_clock::now();
      if (due > now) {
        std::this_thread::sleep_until(due);
        waited += std::chrono::steady_clock::now() - now;
      }
    }
    // (1) Moving obstacles step; a bird stepping into a drone is a collision. Birds first move at tick 1:
    // tick 0 is takeoff, when the drones sense their surroundings before anything has moved.
    if (tick > 0) world.step_birds(tick);
    crash(auditor.after_birds(positions, flying));
    // (2) Sensing.
    events.clear();
    world.sense(tick, positions, flying, config.sensing, events);
    producer.push_bulk(events.data(), events.size());
    // (3) CEP and (4) the actors decide and lock; the World moves the drones; the cells left are released.
    before = positions;
    const std::span<const Decision> decisions = swarm.decide(tick);
    for (std::size_t i = 0; i < n; ++i) {
      if (flying[i] && decisions[i].kind == Decision::Kind::move) positions[i] = decisions[i].next;
    }
    swarm.moved();
    // (5) The auditor.
    crash(auditor.after_drones(before, positions, flying));
    if (config.locks) auditor.check_locks(swarm.locks(), positions, flying);
    auditor.detections(positions, flying);
    for (std::size_t i = 0; i < n; ++i) {
      if (flying[i] && arrived_at[i] < 0 && positions[i] == s.destinations[i]) arrived_at[i] = tick + 1;
    }
    if (config.trajectories) write_trajectory(*config.trajectories, tick, positions, flying, world);
  }
  const auto finished = std::chrono::steady_clock::now();
  std::vector<DroneTally> tallies(n);
  for (std::size_t i = 0; i < n; ++i) {
    const agents::DroneState& d = swarm.drone(static_cast<lockgrid::DroneId>(i));
    tallies[i] = {d.moves, d.hovers, d.backtrack_episodes, d.avoidance_ticks};
  }
  m.approach = "proposed";
  m.mode = config.mode;
  m.threads = sc.threads;
  m.events = swarm.stage().counters().drained;
  m.matches = swarm.stage().counters().matches;
  finish_metrics(m, s, tallies, arrived_at, flying, auditor, tick);
  m.t_ms = std::chrono::duration<double, std::milli>(finished - started - waited).count();
  return m;
}

RunMetrics run_pibt(const Scenario& s, const RunConfig& config) {
  const auto started = std::chrono::steady_clock::now();
  World world(s);
  Auditor auditor(s, world);
  const lockgrid::GridShape shape = s.shape();
  baselines::Pibt planner(shape, s.starts, s.destinations, s.seed);
  const std::size_t n = s.starts.size();
  std::vector<Cell> positions = s.starts, before(n);
  std::vector<bool> flying(n, true);
  std::vector<std::int64_t> arrived_at(n, -1);
  std::vector<DroneTally> tallies(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (positions[i] == s.destinations[i]) arrived_at[i] = 0;
  }
  std::vector<cep::Event> events;
  std::vector<Cell> birds_reach;
  RunMetrics m;
  std::uint32_t tick = 0;
  auto crash = [&](const std::vector<std::size_t>& who) {
    for (std::size_t d : who) flying[d] = false;
  };
  auto done = [&] {
    for (std::size_t i = 0; i < n; ++i) {
      if (flying[i] && arrived_at[i] < 0) return false;
    }
    return true;
  };
  for (; tick < s.max_ticks && !done(); ++tick) {
    if (tick > 0) world.step_birds(tick);
    crash(auditor.after_birds(positions, flying));
    // What the swarm senses reaches PIBT directly (it has no CEP stage): static obstacles stay known,
    // birds block their cell and every cell they can enter next, this tick.
    events.clear();
    world.sense(tick, positions, flying, config.sensing, events);
    birds_reach.clear();
    for (const cep::Event& e : events) {
      if (e.type == cep::StreamType::SObsEvent) planner.add_static_obstacle({e.x, e.y, e.z});
      if (e.type != cep::StreamType::MObsEvent) continue;
      birds_reach.push_back({e.x, e.y, e.z});
      for (const Cell& step : lockgrid::kFaceSteps) birds_reach.push_back({e.x + step.x, e.y + step.y, e.z + step.z});
    }
    planner.set_blocked_this_tick(birds_reach);
    planner.set_positions(positions, flying);
    before = positions;
    const std::vector<Cell>& next = planner.step();
    for (std::size_t i = 0; i < n; ++i) {
      if (!flying[i]) continue;
      if (next[i] != positions[i]) {
        positions[i] = next[i];
        ++tallies[i].moves;
      } else if (positions[i] != s.destinations[i]) {
        ++tallies[i].hovers;
        ++tallies[i].avoidance_ticks;
      }
    }
    crash(auditor.after_drones(before, positions, flying));
    auditor.detections(positions, flying);
    for (std::size_t i = 0; i < n; ++i) {
      if (flying[i] && arrived_at[i] < 0 && positions[i] == s.destinations[i]) arrived_at[i] = tick + 1;
    }
    if (config.trajectories) write_trajectory(*config.trajectories, tick, positions, flying, world);
  }
  const auto finished = std::chrono::steady_clock::now();
  m.approach = "pibt";
  m.mode = RunMode::deterministic;  // one central planner: the mode and the threads do not apply
  m.threads = 1;
  finish_metrics(m, s, tallies, arrived_at, flying, auditor, tick);
  m.t_ms = std::chrono::duration<double, std::milli>(finished - started).count();
  return m;
}

RunMetrics run_approach(const std::string& approach, const Scenario& s, const RunConfig& config) {
  if (approach == "proposed") return run_proposed(s, config);
  if (approach == "pibt") return run_pibt(s, config);
  throw std::invalid_argument("unknown approach '" + approach + "' (known: proposed, pibt)");
}

}  // namespace swarmgrid::runtime
