// `proposed`: the paper's system (CEP stage, prediction sinks, lock table, UAV actors) through the embedding
// API, runtime::Swarm: the simulator is one client of it. `guided`: the same system with the guided step
// (agents/navigator.hpp, GUIDED: distance to go over the known obstacles, giving way drone to drone).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <optional>
#include <span>
#include <string>
#include <thread>

#include "swarmgrid/approaches/approach.hpp"
#include "swarmgrid/runtime/swarm.hpp"

namespace swarmgrid::approaches {

namespace {

using runtime::Cell;

class ProposedPilot final : public runtime::Pilot {
 public:
  ProposedPilot(const runtime::Scenario& s, const runtime::RunConfig& config, bool guided)
      : config_(config), swarm_(swarm_config(s, config, guided, slow_tiles_)) {
    for (std::size_t i = 0; i < s.starts.size(); ++i) {
      try {
        swarm_.add_drone(s.starts[i], s.destinations[i], runtime::move_every_of(s, i));
      } catch (const lockgrid::ProtocolError&) {
        throw runtime::ScenarioError(s.name + ": drones[" + std::to_string(i) + "].start is held at takeoff");
      }
    }
    producer_.emplace(swarm_.events().make_producer());
  }
  void sensed(std::uint32_t, const std::vector<cep::Event>& events, const std::vector<Cell>&, const std::vector<bool>&) override {
    refused_ += events.size() - producer_->push_bulk(events.data(), events.size());  // a refusal is a lost reading
  }
  void decide(std::uint32_t tick, std::vector<Cell>& next) override {
    decisions_ = swarm_.decide(tick);
    for (std::size_t i = 0; i < next.size(); ++i) {
      if (decisions_[i].kind == runtime::Decision::Kind::move) next[i] = decisions_[i].next;
    }
  }
  std::span<const runtime::Decision> decisions() const override { return decisions_; }
  bool holds_cells() const override { return config_.locks; }
  // Reconciled with where the drones are: a drone that did not move (a stall, a failure) keeps its cell.
  void moved(const std::vector<Cell>& positions) override { swarm_.moved(positions); }
  bool takes(runtime::Fault) const override { return true; }
  bool takes_move_every() const override { return true; }
  const agents::KnownMap* known_obstacles() const override { return &swarm_.known_obstacles(); }
  void crashed(std::size_t d) override { swarm_.remove_drone(static_cast<lockgrid::DroneId>(d)); }
  bool retarget(std::size_t d, const Cell& destination) override {
    swarm_.set_destination(static_cast<lockgrid::DroneId>(d), destination);
    return true;
  }
  runtime::PilotCosts costs() const override {
    const runtime::SwarmPhaseTimes& t = swarm_.phase_times();
    return {t.cep_ns, t.sinks_ns, swarm_.events_received(), swarm_.matches(), refused_};
  }
  void audit(runtime::Auditor& auditor, const std::vector<Cell>& positions, const std::vector<bool>& flying) override {
    if (config_.locks) auditor.check_locks(swarm_.locks(), swarm_.held(), positions, flying);
  }
  // The navigator's backtrack episodes and avoidance ticks (redirecting, hovering, evading, backtracking).
  std::vector<runtime::OwnCounts> own_counts(std::size_t drones) const override {
    std::vector<runtime::OwnCounts> out;
    for (std::size_t d = 0; d < drones; ++d) {
      const agents::DroneState& state = swarm_.drone(static_cast<lockgrid::DroneId>(d));
      out.push_back({state.backtrack_episodes, state.avoidance_ticks});
    }
    return out;
  }
  void finish(runtime::RunMetrics& m) override {
    m.mode = config_.mode;
    m.threads = std::max(1u, config_.threads);
    m.events = swarm_.events_received();
    m.matches = swarm_.matches();
    m.tile_concurrency = swarm_.max_tile_concurrency();
    const cep::StageCounters c = swarm_.counters();
    m.refused = refused_;
    m.late = c.late;
    m.early_dropped = c.early_dropped;
    m.out_of_range = c.out_of_range;
    m.duplicates = c.duplicates;
    m.unknown_names = c.unknown_names;
    // relaxed: the tile tasks that counted were joined by the arena's wait before decide() returned.
    m.injected[runtime::Fault::slow_worker] += slow_tiles_.load(std::memory_order_relaxed);
  }

 private:
  static runtime::SwarmConfig swarm_config(const runtime::Scenario& s, const runtime::RunConfig& config, bool guided,
                                           std::atomic<std::uint64_t>& slow_tiles) {
    runtime::SwarmConfig sc;
    sc.x = s.x;
    sc.y = s.y;
    sc.z = s.z;
    sc.margin = s.sensing_range;  // arriving birds wait outside the zone, within sensing range
    sc.tick_ms = s.tick_ms;
    sc.navigation = s.navigation;
    sc.navigation.use_hazards = config.hazards;
    sc.navigation.use_locks = config.locks;
    sc.navigation.evade_moving = s.navigation.evade_moving && config.evade;
    sc.guided = guided;
    sc.mode = config.mode;
    sc.threads = std::max(1u, config.threads);
    sc.tiles = config.tiles;
    sc.seed = s.seed;
    sc.static_names = static_cast<cep::NameId>(s.static_obstacles.size());  // a static obstacle's name is its index
    // Room for the most events one tick can carry: a location per drone, a report per bird, every static
    // obstacle at once (each is reported once, at most all in one tick).
    sc.queue_capacity = std::max<std::size_t>(1u << 16, s.starts.size() + s.birds.count + s.static_obstacles.size());
    // slow-worker: a struck tile's actor task waits one tick interval before its drones step.
    if (config.faults[runtime::Fault::slow_worker] > 0) {
      sc.before_tile = [plan = config.faults, seed = s.seed, ms = s.tick_ms, &slow_tiles](std::size_t tile, cep::Tick t) {
        if (!runtime::strikes(plan, runtime::Fault::slow_worker, seed, t, tile)) return;
        slow_tiles.fetch_add(1, std::memory_order_relaxed);  // relaxed: a count, read after the tasks were joined
        std::this_thread::sleep_for(std::chrono::milliseconds(ms));
      };
    }
    return sc;
  }
  const runtime::RunConfig& config_;
  std::atomic<std::uint64_t> slow_tiles_{0};  // slow-worker faults injected (the tile tasks count them)
  std::span<const runtime::Decision> decisions_;  // the last decide()'s, valid until the next
  runtime::Swarm swarm_;
  std::optional<cep::EventQueue::Producer> producer_;
  std::uint64_t refused_ = 0;
};

class Proposed final : public Approach {
 public:
  explicit Proposed(bool guided) : guided_(guided) {}
  std::string_view name() const noexcept override { return guided_ ? "guided" : "proposed"; }
  std::string_view summary() const noexcept override {
    return guided_ ? "the paper's system with each drone steering by its distance to go over the obstacles known so far, "
                     "and giving way drone to drone by priority (PIBT's inheritance, decided locally)"
                   : "the paper's system (Ashraf, Majd and Troubitsyna): CEP hazards, CAS lock table, stochastic greedy actors";
  }
  std::unique_ptr<runtime::Pilot> pilot(const runtime::Scenario& s, const runtime::RunConfig& config) const override {
    return std::make_unique<ProposedPilot>(s, config, guided_);
  }

 private:
  bool guided_;
};

}  // namespace

std::unique_ptr<Approach> make_proposed() { return std::make_unique<Proposed>(false); }
std::unique_ptr<Approach> make_guided() { return std::make_unique<Proposed>(true); }

}  // namespace swarmgrid::approaches
