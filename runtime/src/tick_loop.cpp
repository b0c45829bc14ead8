// The tick loop (tick_loop.hpp).
#include "swarmgrid/runtime/tick_loop.hpp"

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <thread>

#include "swarmgrid/runtime/auditor.hpp"
#include "swarmgrid/runtime/recording.hpp"
#include "swarmgrid/runtime/tiles.hpp"
#include "swarmgrid/runtime/world.hpp"

namespace swarmgrid::runtime {

const char* to_string(RunMode m) noexcept { return m == RunMode::concurrent ? "concurrent" : "deterministic"; }

// The loop's tallies (metrics.hpp): a move when a drone's cell changed, a hover when it stayed away from
// its destination. T runs from before the World is built to the last tick, the pilot's set-up included.
// Lifelong flight: no drone arrives for good, so the run lasts max_ticks; a drone at its destination after
// the audit is given its next one.
namespace {

// The World re-reports a sensed static obstacle until the approach knows it (World::sense): known when
// in the approach's known-obstacle map, or, for an approach that keeps none, when its report reached it.
void acknowledge_obstacles(World& world, const Pilot& pilot, const std::vector<cep::Event>& delivered_events,
                           std::vector<lockgrid::CellIndex>& delivered) {
  if (world.unacknowledged() == 0) return;
  if (const agents::KnownMap* known = pilot.known_obstacles()) {
    world.acknowledge([&](lockgrid::CellIndex c) { return known->blocked(c); });
    return;
  }
  delivered.clear();
  for (const cep::Event& e : delivered_events) {
    const Cell c{e.x, e.y, e.z};
    if (e.type == cep::StreamType::SObsEvent && world.shape().contains(c)) delivered.push_back(world.shape().index_of(c));
  }
  std::sort(delivered.begin(), delivered.end());
  world.acknowledge([&](lockgrid::CellIndex c) { return std::binary_search(delivered.begin(), delivered.end(), c); });
}

// The recording's state of each drone this tick (recording.hpp): from the approach's decisions when it
// gives them, else from the moves.
void recorded_states(std::span<const Decision> decisions, const std::vector<bool>& shown, const std::vector<Cell>& before,
                     const std::vector<Cell>& after, const std::vector<Cell>& destinations, std::vector<RecordedState>& out) {
  out.assign(after.size(), RecordedState::crashed);
  for (std::size_t i = 0; i < after.size(); ++i) {
    if (!shown[i]) continue;
    const bool moved = after[i] != before[i];
    RecordedState st = moved ? RecordedState::flying : after[i] == destinations[i] ? RecordedState::arrived : RecordedState::hovering;
    if (i < decisions.size()) {
      const Decision& d = decisions[i];
      switch (d.kind) {
        case Decision::Kind::move:
          st = d.reason == agents::Reason::redirect    ? RecordedState::redirecting
               : d.reason == agents::Reason::evade     ? RecordedState::evading
               : d.reason == agents::Reason::backtrack ? RecordedState::backtracking
                                                       : RecordedState::flying;
          break;
        case Decision::Kind::hover: st = d.reason == agents::Reason::resting ? RecordedState::resting : RecordedState::hovering; break;
        case Decision::Kind::arrived: st = RecordedState::arrived; break;
        case Decision::Kind::removed: st = RecordedState::crashed; break;
      }
    }
    out[i] = st;
  }
}

// A fault the pilot does not take, or drones of different speeds for one that flies one speed: NotTaken,
// before the first tick.
void refuse_what_it_does_not_take(const Scenario& s, const FaultPlan& faults, bool speeds, const Pilot& pilot) {
  for (std::size_t k = 0; k < kFaultKinds; ++k) {
    const auto f = static_cast<Fault>(k);
    if (faults[f] > 0 && !pilot.takes(f)) {
      throw NotTaken("--fault " + std::string(fault_name(f)) + ": the approach does not take it (" +
                     (f == Fault::slow_worker ? "it has no tile tasks" : "it flies its own plan and does not read the drones' positions back") +
                     "; proposed and guided do)");
    }
  }
  if (speeds && !pilot.takes_move_every()) {
    throw NotTaken(s.name + ": drones[].move_every: the approach flies every drone at one speed (proposed and guided take it)");
  }
}

}  // namespace

RunMetrics fly(const Scenario& s, const RunConfig& config, const std::function<std::unique_ptr<Pilot>()>& make_pilot) {
  using Clock = std::chrono::steady_clock;
  const auto started = Clock::now();
  World world(s, Tiling::of(s.z, std::uint64_t{s.x} * s.y, config.tiles, std::max(1u, config.threads)));
  Auditor auditor(s, world);
  // The loop's own per-tile phases (sensing, detections) on the run's workers; their results do not
  // depend on the workers or the tiles (tiles.hpp).
  TileRunner runner(std::max(1u, config.threads));
  const std::unique_ptr<Pilot> owned = make_pilot();
  Pilot& pilot = *owned;
  const FaultPlan& faults = config.faults;
  const bool speeds = std::any_of(s.move_every.begin(), s.move_every.end(), [](std::uint32_t k) { return k > 1; });
  refuse_what_it_does_not_take(s, faults, speeds, pilot);
  // A drone that enters a static obstacle the approach knew of (it is in the lock table: never, with the
  // locks) counts in soc_known; only a move can enter one.
  const agents::KnownMap* const known = pilot.known_obstacles();
  // Heterogeneous speeds: whether drone i may move at tick t (agents::moves_at, the drone's own rule).
  const auto turn = [&](std::size_t i, std::uint32_t t) { return agents::moves_at(agents::hash_words(s.seed, i), move_every_of(s, i), t); };
  EventFaults network(faults, s.seed);  // the events' faults, between sensing and the approach
  FaultCounts drone_faults;             // stall and fail
  const std::size_t n = s.starts.size();
  std::vector<Cell> positions = s.starts, before(n), next(n), destinations = s.destinations;
  std::vector<bool> flying(n, true);
  // fail: a drone that died in flight stays in its cell (flying, for the auditor: it is still there) but
  // moves, senses and reports nothing more, and is no longer waited for.
  std::vector<bool> dead(n, false), alive;
  std::vector<lockgrid::CellIndex> delivered;  // this tick's SObsEvents that reached the approach, by cell
  std::vector<std::int64_t> arrived_at(n, -1);
  std::vector<DroneTally> tallies(n);
  std::vector<std::uint64_t> legs(s.lifelong ? n : 0, 0);  // lifelong: destinations reached so far, per drone
  std::uint64_t arrivals = 0;
  // Lifelong flight: a drone at its destination is given its next one (from the next tick on).
  auto retarget_arrived = [&] {
    for (std::size_t i = 0; i < n; ++i) {
      if (!flying[i] || positions[i] != destinations[i]) continue;
      ++arrivals;
      destinations[i] = world.lifelong_destination(i, ++legs[i]);
      if (!pilot.retarget(i, destinations[i])) throw ScenarioError(s.name + ": lifelong: the approach cannot take a new destination");
    }
  };
  for (std::size_t i = 0; i < n; ++i) {
    flying[i] = pilot.takes_off(i);
    if (flying[i] && positions[i] == destinations[i] && !s.lifelong) arrived_at[i] = 0;
  }
  if (s.lifelong) retarget_arrived();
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
    if (s.lifelong) return false;
    for (std::size_t i = 0; i < n; ++i) {
      if (flying[i] && !dead[i] && (arrived_at[i] < 0 || (s.all_at_once && positions[i] != destinations[i]))) return false;
    }
    return true;
  };
  // Profiling (config.phases): the clock between phases, summed over the ticks from warmup_ticks on.
  TickPhaseTimes* const phases = config.phases;
  if (phases) *phases = {};
  PilotCosts costs_at_warmup;
  std::uint64_t arrivals_at_warmup = 0;
  double decide_ns = 0;
  const auto ns = [](Clock::duration d) { return std::chrono::duration<double, std::nano>(d).count(); };
  Clock::time_point mark;
  const auto lap = [&](double TickPhaseTimes::*phase, bool measured) {
    const auto now = Clock::now();
    if (measured) phases->*phase += ns(now - mark);
    mark = now;
  };
  std::chrono::steady_clock::duration waited{0};
  std::vector<bool> shown;
  std::vector<RecordedState> states;
  std::vector<Cell> held;
  for (; tick < s.max_ticks && !done(); ++tick) {
    const bool measured = phases && tick >= config.warmup_ticks;
    if (phases && tick == config.warmup_ticks) {
      costs_at_warmup = pilot.costs();
      arrivals_at_warmup = arrivals;
    }
    // The recording shows the drones flying when the tick began, so that a drone that crashes during the
    // tick is recorded where it crashed and the offline judge sees every collision the auditor counts.
    if (config.trajectories) shown = flying;
    if (config.real_time) {
      // The clock: tick t starts t * tick_ms after the run began, or at once when the tick before it
      // overran its interval (the ticks after it run back to back until the clock is caught up).
      const auto due = started + std::chrono::milliseconds(static_cast<std::int64_t>(tick) * s.tick_ms);
      const auto now = Clock::now();
      if (due > now) {
        std::this_thread::sleep_until(due);
        waited += Clock::now() - now;
      } else if (tick > 0 && now > due) {
        m.overruns.push_back(tick - 1);
      }
    }
    if (measured) {
      ++phases->ticks;
      for (std::size_t i = 0; i < n; ++i) phases->drone_ticks += flying[i] ? 1u : 0u;
    }
    if (phases) mark = Clock::now();
    // (1) Moving obstacles step; a bird stepping into a drone is a collision. Birds first move at tick 1:
    // tick 0 is takeoff, when the drones sense their surroundings before anything has moved.
    if (tick > 0) world.step_birds(tick);
    crash(auditor.after_birds(positions, flying));
    if (phases) lap(&TickPhaseTimes::birds_ns, measured);
    // fail: drones in flight die at the fault's rate (they stop before sensing).
    if (faults[Fault::fail] > 0) {
      for (std::size_t i = 0; i < n; ++i) {
        if (!flying[i] || dead[i] || arrived_at[i] >= 0 || !strikes(faults, Fault::fail, s.seed, tick, i)) continue;
        dead[i] = true;
        ++drone_faults[Fault::fail];
      }
      alive.assign(n, false);
      for (std::size_t i = 0; i < n; ++i) alive[i] = flying[i] && !dead[i];
    }
    // (2) Sensing, and the events' faults on their way to the approach.
    events.clear();
    world.sense(tick, positions, faults[Fault::fail] > 0 ? alive : flying, config.sensing, events, &runner);
    if (!config.rereport) world.acknowledge([](lockgrid::CellIndex) { return true; });  // the ablation: one report each
    if (faults.any()) network.deliver(tick, events);
    pilot.sensed(tick, events, positions, flying);
    if (phases) lap(&TickPhaseTimes::sensing_ns, measured);
    // (3)-(4) The approach decides; the World moves the drones.
    before = positions;
    next = positions;
    pilot.decide(tick, next);
    if (phases) {
      const auto now = Clock::now();
      if (measured) decide_ns += ns(now - mark);
      mark = now;
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (!flying[i] || dead[i]) continue;
      if (next[i] != positions[i] && faults[Fault::stall] > 0 && strikes(faults, Fault::stall, s.seed, tick, i)) {
        ++drone_faults[Fault::stall];
        next[i] = positions[i];  // stall: the move does not happen
      }
      const bool my_turn = !speeds || turn(i, tick);
      if (next[i] != positions[i]) {
        if (!my_turn) throw std::logic_error("drone " + std::to_string(i) + " moved at tick " + std::to_string(tick) + ", not its turn (move_every)");
        positions[i] = next[i];
        ++tallies[i].moves;
        if (known && world.is_static(positions[i]) && known->blocked(world.shape().index_of(positions[i]))) ++m.soc_known;
      } else if (positions[i] != destinations[i] && my_turn) {
        ++tallies[i].hovers;  // a resting drone (not its turn) is not hovering
      }
    }
    pilot.moved(positions);
    acknowledge_obstacles(world, pilot, events, delivered);
    if (phases) lap(&TickPhaseTimes::actors_ns, measured);
    // (5) The auditor.
    crash(auditor.after_drones(before, positions, flying, &runner));
    pilot.audit(auditor, positions, flying);
    auditor.detections(positions, flying, &runner);
    if (s.lifelong) {
      retarget_arrived();
    } else {
      for (std::size_t i = 0; i < n; ++i) {
        if (flying[i] && arrived_at[i] < 0 && positions[i] == destinations[i]) arrived_at[i] = tick + 1;
      }
    }
    if (phases) lap(&TickPhaseTimes::audit_ns, measured);
    if (config.trajectories) {
      recorded_states(pilot.decisions(), shown, before, positions, destinations, states);
      held.assign(n, Cell{-1, -1, -1});  // none
      if (pilot.holds_cells()) {
        const std::span<const Decision> decisions = pilot.decisions();
        for (std::size_t i = 0; i < decisions.size() && i < n; ++i) {
          if (shown[i] && decisions[i].kind == Decision::Kind::move) held[i] = decisions[i].next;
        }
      }
      write_recording_tick(*config.trajectories, tick, positions, shown, world, states, pilot.holds_cells() ? &held : nullptr);
    }
    if (config.on_tick) config.on_tick(tick, positions);
  }
  const auto finished = Clock::now();
  if (phases) {
    // The approach's decide() split into its CEP stage, its sinks and the rest (the actors).
    const PilotCosts end = pilot.costs();
    phases->stage = {end.cep_ns - costs_at_warmup.cep_ns, end.sinks_ns - costs_at_warmup.sinks_ns,
                     end.events - costs_at_warmup.events, end.matches - costs_at_warmup.matches,
                     end.refused - costs_at_warmup.refused};
    phases->cep_ns = phases->stage.cep_ns;
    phases->sinks_ns = phases->stage.sinks_ns;
    phases->actors_ns += decide_ns - phases->cep_ns - phases->sinks_ns;
    phases->arrivals = arrivals - arrivals_at_warmup;
  }
  m.mode = RunMode::deterministic;
  m.threads = 1;
  pilot.finish(m);
  m.faults = faults.spec();
  for (std::size_t k = 0; k < kFaultKinds; ++k) m.injected.injected[k] += network.counts().injected[k] + drone_faults.injected[k];
  m.failed = static_cast<std::uint32_t>(std::count(dead.begin(), dead.end(), true));
  m.tile_concurrency = std::max(m.tile_concurrency, runner.max_concurrency());
  finish_metrics(m, s, tallies, pilot.own_counts(n), arrived_at, flying, auditor, tick);
  m.t_ms = std::chrono::duration<double, std::milli>(finished - started - waited).count();
  return m;
}

}  // namespace swarmgrid::runtime
