#include "swarmgrid/runtime/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <optional>
#include <random>
#include <thread>

#include <nlohmann/json.hpp>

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

}  // namespace

void write_recording_header(std::ostream& out, const Scenario& s, const std::string& experiment) {
  nlohmann::json header = {{"experiment", experiment},
                           {"seed", s.seed},
                           {"zone", {s.x, s.y, s.z}},
                           {"static_obstacles", nlohmann::json::array()},
                           {"destinations", nlohmann::json::array()}};
  for (const Cell& o : s.static_obstacles) header["static_obstacles"].push_back({o.x, o.y, o.z});
  for (const Cell& d : s.destinations) header["destinations"].push_back({d.x, d.y, d.z});
  out << header.dump() << '\n';
}

namespace {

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
  StaticMap map(s);
  for (std::size_t i = 0; i < n; ++i) {
    m.ahc += static_cast<double>(tallies[i].hovers);
    m.abc += static_cast<double>(tallies[i].backtrack_episodes);
    m.cat_ticks += static_cast<double>(tallies[i].avoidance_ticks);
    if (arrived_at[i] < 0 || !flying[i]) continue;
    ++m.arrived;
    moves += static_cast<double>(tallies[i].moves);
    m.llr = std::max<std::uint64_t>(m.llr, tallies[i].moves);
    const auto shortest = static_cast<std::uint64_t>(map.shortest_path_length(s.starts[i], s.destinations[i]));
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

// One approach's side of the tick loop. The loop (fly) owns the World, the auditor, the true positions,
// crashes, arrivals, pacing and trajectories, so that every approach is judged by the same code.
class Pilot {
 public:
  virtual ~Pilot() = default;
  // Before tick 0: false keeps drone d on the ground (it found no plan).
  virtual bool takes_off(std::size_t /*d*/) { return true; }
  // Phase 2: what was sensed this tick, given where the flying drones truly are.
  virtual void sensed(std::uint32_t tick, const std::vector<cep::Event>& events, const std::vector<Cell>& positions,
                      const std::vector<bool>& flying) = 0;
  // Phases 3-4: `next` holds the positions on entry; the pilot sets the flying drones' next cells.
  virtual void decide(std::uint32_t tick, std::vector<Cell>& next) = 0;
  // The World moved the drones.
  virtual void moved() {}
  virtual void crashed(std::size_t /*d*/) {}
  // Phase 5, the approach's own invariants (the proposed system's locks).
  virtual void audit(Auditor& /*auditor*/, const std::vector<Cell>& /*positions*/, const std::vector<bool>& /*flying*/) {}
  // After the last tick: the pilot may replace the loop's tallies with its own and add its counters.
  virtual void finish(RunMetrics& /*m*/, std::vector<DroneTally>& /*tallies*/) {}
};

// The tick loop of DESIGN.md's phases. `started` is when the run's compute began (the pilot's set-up,
// such as offline planning, counts in T). The loop's tallies: a move when a drone's cell changed, a hover
// when it stayed away from its destination.
RunMetrics fly(const Scenario& s, const RunConfig& config, World& world, Auditor& auditor, Pilot& pilot,
               std::chrono::steady_clock::time_point started) {
  const std::size_t n = s.starts.size();
  std::vector<Cell> positions = s.starts, before(n), next(n);
  std::vector<bool> flying(n, true);
  std::vector<std::int64_t> arrived_at(n, -1);
  std::vector<DroneTally> tallies(n);
  for (std::size_t i = 0; i < n; ++i) {
    flying[i] = pilot.takes_off(i);
    if (flying[i] && positions[i] == s.destinations[i]) arrived_at[i] = 0;
  }
  std::vector<cep::Event> events;
  RunMetrics m;
  std::uint32_t tick = 0;
  auto crash = [&](const std::vector<std::size_t>& who) {
    for (std::size_t d : who) {
      if (!flying[d]) continue;
      flying[d] = false;
      pilot.crashed(d);  // a crashed drone leaves the mission
    }
  };
  auto done = [&] {
    for (std::size_t i = 0; i < n; ++i) {
      if (flying[i] && arrived_at[i] < 0) return false;
    }
    return true;
  };
  std::chrono::steady_clock::duration waited{0};
  std::vector<bool> shown;
  for (; tick < s.max_ticks && !done(); ++tick) {
    // The recording shows the drones flying when the tick began, so that a drone that crashes during the
    // tick is recorded where it crashed and the offline judge sees every collision the auditor counts.
    if (config.trajectories) shown = flying;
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
    pilot.sensed(tick, events, positions, flying);
    // (3)-(4) The approach decides; the World moves the drones.
    before = positions;
    next = positions;
    pilot.decide(tick, next);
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
    pilot.moved();
    // (5) The auditor.
    crash(auditor.after_drones(before, positions, flying));
    pilot.audit(auditor, positions, flying);
    auditor.detections(positions, flying);
    for (std::size_t i = 0; i < n; ++i) {
      if (flying[i] && arrived_at[i] < 0 && positions[i] == s.destinations[i]) arrived_at[i] = tick + 1;
    }
    if (config.trajectories) write_trajectory(*config.trajectories, tick, positions, shown, world);
  }
  const auto finished = std::chrono::steady_clock::now();
  m.mode = RunMode::deterministic;
  m.threads = 1;
  pilot.finish(m, tallies);
  finish_metrics(m, s, tallies, arrived_at, flying, auditor, tick);
  m.t_ms = std::chrono::duration<double, std::milli>(finished - started - waited).count();
  return m;
}

// The paper's system through the embedding API (the simulator is one client of Swarm).
class ProposedPilot final : public Pilot {
 public:
  ProposedPilot(const Scenario& s, const RunConfig& config) : config_(config), swarm_(swarm_config(s, config)) {
    for (std::size_t i = 0; i < s.starts.size(); ++i) {
      try {
        swarm_.add_drone(s.starts[i], s.destinations[i]);
      } catch (const lockgrid::ProtocolError&) {
        throw ScenarioError(s.name + ": drones[" + std::to_string(i) + "].start is held at takeoff");
      }
    }
    producer_.emplace(swarm_.events().make_producer());
  }
  void sensed(std::uint32_t, const std::vector<cep::Event>& events, const std::vector<Cell>&,
              const std::vector<bool>&) override {
    producer_->push_bulk(events.data(), events.size());
  }
  void decide(std::uint32_t tick, std::vector<Cell>& next) override {
    const std::span<const Decision> decisions = swarm_.decide(tick);
    for (std::size_t i = 0; i < next.size(); ++i) {
      if (decisions[i].kind == Decision::Kind::move) next[i] = decisions[i].next;
    }
  }
  void moved() override { swarm_.moved(); }
  void crashed(std::size_t d) override { swarm_.remove_drone(static_cast<lockgrid::DroneId>(d)); }
  void audit(Auditor& auditor, const std::vector<Cell>& positions, const std::vector<bool>& flying) override {
    if (config_.locks) auditor.check_locks(swarm_.locks(), positions, flying);
  }
  void finish(RunMetrics& m, std::vector<DroneTally>& tallies) override {
    for (std::size_t i = 0; i < tallies.size(); ++i) {
      const agents::DroneState& d = swarm_.drone(static_cast<lockgrid::DroneId>(i));
      tallies[i] = {d.moves, d.hovers, d.backtrack_episodes, d.avoidance_ticks};  // the navigator's own counts
    }
    m.approach = "proposed";
    m.mode = config_.mode;
    m.threads = std::max(1u, config_.threads);
    m.events = swarm_.stage().counters().drained;
    m.matches = swarm_.stage().counters().matches;
  }

 private:
  static SwarmConfig swarm_config(const Scenario& s, const RunConfig& config) {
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
    return sc;
  }
  const RunConfig& config_;
  Swarm swarm_;
  std::optional<cep::EventQueue::Producer> producer_;
};

// PIBT: what the swarm senses reaches the planner directly (it has no CEP stage): static obstacles stay
// known, birds block their cell and every cell they can enter next, this tick.
class PibtPilot final : public Pilot {
 public:
  explicit PibtPilot(const Scenario& s) : planner_(s.shape(), s.starts, s.destinations, s.seed) {}
  void sensed(std::uint32_t, const std::vector<cep::Event>& events, const std::vector<Cell>& positions,
              const std::vector<bool>& flying) override {
    birds_reach_.clear();
    for (const cep::Event& e : events) {
      if (e.type == cep::StreamType::SObsEvent) planner_.add_static_obstacle({e.x, e.y, e.z});
      if (e.type != cep::StreamType::MObsEvent) continue;
      birds_reach_.push_back({e.x, e.y, e.z});
      for (const Cell& step : lockgrid::kFaceSteps) birds_reach_.push_back({e.x + step.x, e.y + step.y, e.z + step.z});
    }
    planner_.set_blocked_this_tick(birds_reach_);
    planner_.set_positions(positions, flying);
  }
  // The loop moves only the flying drones; PIBT leaves the others where they are anyway.
  void decide(std::uint32_t, std::vector<Cell>& next) override { next = planner_.step(); }
  void finish(RunMetrics& m, std::vector<DroneTally>&) override { m.approach = "pibt"; }

 private:
  baselines::Pibt planner_;
  std::vector<Cell> birds_reach_;
};

std::uint64_t drone_seed(std::uint64_t seed, std::size_t drone, std::uint64_t tag) {
  std::uint64_t x = seed * 0x9E3779B97F4A7C15ULL ^ (drone + 1) * 0xBF58476D1CE4E5B9ULL ^ tag;
  x ^= x >> 31;
  return x * 0x94D049BB133111EBULL;
}

// The offline planners: a plan per drone at takeoff, flown one cell per tick; PSO replans on detecting a
// moving obstacle.
class PlannedPilot final : public Pilot {
 public:
  enum class Kind : std::uint8_t { pso, ga, rrt, rrt_star };

  PlannedPilot(Kind kind, const Scenario& s, const RunConfig& config)
      : kind_(kind), s_(s), config_(config), known_(s.shape(), s.static_obstacles), plans_(s.starts.size()),
        at_(s.starts.size(), 0), sensed_birds_(s.starts.size()) {
    for (std::size_t i = 0; i < s.starts.size(); ++i) {
      plans_[i] = plan(i, known_, s.starts[i]);
      if (plans_[i].empty()) ++unplanned_;
    }
  }
  bool takes_off(std::size_t d) override { return !plans_[d].empty(); }
  void sensed(std::uint32_t, const std::vector<cep::Event>& events, const std::vector<Cell>& positions,
              const std::vector<bool>& flying) override {
    if (kind_ != Kind::pso) return;  // the other baselines fly their plans whatever they sense
    birds_.clear();
    for (const cep::Event& e : events) {
      if (e.type == cep::StreamType::MObsEvent) birds_.push_back({e.name, Cell{e.x, e.y, e.z}});
    }
    for (std::size_t d = 0; d < positions.size(); ++d) {
      if (!flying[d] || positions[d] == s_.destinations[d]) continue;
      // What drone d detects itself: the birds within its sensing range. A new detection (a bird it did
      // not see at the previous tick, or saw in another cell) makes it plan again with PSO.
      std::vector<SensedBird>& mine = mine_;
      mine.clear();
      for (const SensedBird& b : birds_) {
        if (std::max({std::abs(b.at.x - positions[d].x), std::abs(b.at.y - positions[d].y),
                      std::abs(b.at.z - positions[d].z)}) <= s_.sensing_range) {
          mine.push_back(b);
        }
      }
      if (mine.empty() || mine == sensed_birds_[d]) {
        sensed_birds_[d].swap(mine);
        continue;
      }
      KnownMap map = known_;
      for (const SensedBird& b : mine) {
        map.block(b.at);
        for (const Cell& step : lockgrid::kFaceSteps) map.block({b.at.x + step.x, b.at.y + step.y, b.at.z + step.z});
      }
      Path fresh;
      if (map.free(positions[d]) && map.free(s_.destinations[d])) fresh = plan(d, map, positions[d]);
      ++replans_;
      if (!fresh.empty()) {  // no better plan found: fly on with the old one
        plans_[d] = std::move(fresh);
        at_[d] = 0;
      }
      sensed_birds_[d].swap(mine);
    }
  }
  void decide(std::uint32_t, std::vector<Cell>& next) override {
    for (std::size_t d = 0; d < next.size(); ++d) {
      if (plans_[d].empty() || at_[d] + 1 >= plans_[d].size()) continue;
      next[d] = plans_[d][++at_[d]];
    }
  }
  void finish(RunMetrics& m, std::vector<DroneTally>&) override {
    static constexpr const char* names[] = {"pso", "ga", "rrt", "rrtstar"};
    m.approach = names[static_cast<std::size_t>(kind_)];
    m.unplanned = unplanned_;
    m.replans = replans_;
  }

 private:
  using KnownMap = baselines::KnownMap;
  using Path = baselines::Path;
  struct SensedBird {
    std::uint32_t name;
    Cell at;
    friend bool operator==(const SensedBird&, const SensedBird&) = default;
  };

  Path plan(std::size_t d, const KnownMap& map, const Cell& from) {
    const Cell& goal = s_.destinations[d];
    const std::uint64_t seed = drone_seed(s_.seed, d, static_cast<std::uint64_t>(kind_) + 1 + (replans_ << 8));
    std::mt19937_64 rng(seed);
    switch (kind_) {
      case Kind::pso: return baselines::PsoPlanner(config_.pso).plan(map, from, goal, rng).path;
      case Kind::ga: return baselines::GreedyGa(config_.ga).plan(map, from, goal, rng).path;
      case Kind::rrt: return baselines::plan_sampling(map, from, goal, config_.rrt, seed).path;
      case Kind::rrt_star: return baselines::plan_sampling(map, from, goal, config_.rrt_star, seed).path;
    }
    return {};
  }

  Kind kind_;
  const Scenario& s_;
  const RunConfig& config_;
  KnownMap known_;
  std::vector<Path> plans_;
  std::vector<std::size_t> at_;  // per drone: its index in its plan
  std::vector<std::vector<SensedBird>> sensed_birds_;
  std::vector<SensedBird> birds_;  // this tick's sensed birds
  std::vector<SensedBird> mine_;   // sensed()'s scratch: the birds one drone detects
  std::uint32_t unplanned_ = 0;
  std::uint64_t replans_ = 0;
};

}  // namespace

RunMetrics run_proposed(const Scenario& s, const RunConfig& config) {
  const auto started = std::chrono::steady_clock::now();
  World world(s);
  Auditor auditor(s, world);
  ProposedPilot pilot(s, config);
  return fly(s, config, world, auditor, pilot, started);
}

RunMetrics run_pibt(const Scenario& s, const RunConfig& config) {
  const auto started = std::chrono::steady_clock::now();
  World world(s);
  Auditor auditor(s, world);
  PibtPilot pilot(s);
  return fly(s, config, world, auditor, pilot, started);
}

RunMetrics run_planned(const std::string& approach, const Scenario& s, const RunConfig& config) {
  PlannedPilot::Kind kind;
  if (approach == "pso") {
    kind = PlannedPilot::Kind::pso;
  } else if (approach == "ga") {
    kind = PlannedPilot::Kind::ga;
  } else if (approach == "rrt") {
    kind = PlannedPilot::Kind::rrt;
  } else if (approach == "rrtstar") {
    kind = PlannedPilot::Kind::rrt_star;
  } else {
    throw std::invalid_argument("unknown offline planner '" + approach + "' (known: pso, ga, rrt, rrtstar)");
  }
  const auto started = std::chrono::steady_clock::now();
  World world(s);
  Auditor auditor(s, world);
  PlannedPilot pilot(kind, s, config);  // the plans at takeoff count in T
  return fly(s, config, world, auditor, pilot, started);
}

RunMetrics run_approach(const std::string& approach, const Scenario& s, const RunConfig& config) {
  if (approach == "proposed") return run_proposed(s, config);
  if (approach == "pibt") return run_pibt(s, config);
  if (approach == "pso" || approach == "ga" || approach == "rrt" || approach == "rrtstar") {
    return run_planned(approach, s, config);
  }
  throw std::invalid_argument("unknown approach '" + approach + "' (known: proposed, pso, ga, rrt, rrtstar, pibt)");
}

}  // namespace swarmgrid::runtime
