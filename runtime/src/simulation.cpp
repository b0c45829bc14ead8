#include "swarmgrid/runtime/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <numeric>
#include <random>

#include <oneapi/tbb/task_arena.h>
#include <oneapi/tbb/task_group.h>

#include "swarmgrid/agents/navigator.hpp"
#include "swarmgrid/cep/prediction.hpp"
#include "swarmgrid/runtime/auditor.hpp"
#include "swarmgrid/runtime/world.hpp"

#if defined(SWARMGRID_TSAN)
#include <sanitizer/tsan_interface.h>
// In the TSan runtime, not declared by GCC 12's <sanitizer/tsan_interface.h>: pause and resume the recording
// of the calling thread's memory accesses.
extern "C" void __tsan_ignore_thread_begin();
extern "C" void __tsan_ignore_thread_end();
#endif

namespace swarmgrid::runtime {

const char* to_string(RunMode m) noexcept { return m == RunMode::concurrent ? "concurrent" : "deterministic"; }

namespace {

// oneTBB is not instrumented, so ThreadSanitizer cannot see that a worker starts a task after the spawning
// thread prepared it, nor that wait() returns after the task finished (../shared/NOTES-toolchain.md).
// These annotations state exactly those two hand-offs, at the one place where the runtime spawns work;
// everything else the actors share (the lock table, the hazard snapshot) is checked by TSan as usual.
// The tokens are namespace-scope objects, not captures: a task must be able to name its token before it
// reads anything its spawner wrote. Its own closure is the exception TSan cannot be told about: oneTBB
// copies the functor into the task after the spawner's release, so the task copies its captures into
// locals with TSan's recording paused (task_begins .. closure_read), and nothing else.
#if defined(SWARMGRID_TSAN)
char g_to_task;    // released by the spawner before run(), acquired first thing in the task
char g_from_task;  // released last thing in the task, acquired by the spawner after wait()
#endif

struct TaskHandOff {
  static void before_spawn() {
#if defined(SWARMGRID_TSAN)
    __tsan_release(&g_to_task);
#endif
  }
  static void task_begins() {
#if defined(SWARMGRID_TSAN)
    __tsan_acquire(&g_to_task);
    __tsan_ignore_thread_begin();
#endif
  }
  static void closure_read() {
#if defined(SWARMGRID_TSAN)
    __tsan_ignore_thread_end();
#endif
  }
  static void task_ends() {
#if defined(SWARMGRID_TSAN)
    __tsan_release(&g_from_task);
#endif
  }
  static void after_wait() {
#if defined(SWARMGRID_TSAN)
    __tsan_acquire(&g_from_task);
#endif
  }
};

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

RunMetrics run_proposed(const Scenario& s, const RunConfig& config) {
  const auto started = std::chrono::steady_clock::now();
  const lockgrid::GridShape shape = s.shape();
  World world(s);
  lockgrid::LockGrid locks(shape);
  // The stage watches the zone and a margin of one sensing range around it, where arriving birds wait.
  const std::int32_t margin = s.sensing_range;
  cep::CepStage stage(cep::StageConfig{{static_cast<std::int32_t>(s.x) + 2 * margin, static_cast<std::int32_t>(s.y) + 2 * margin,
                                        static_cast<std::int32_t>(s.z) + 2 * margin, -margin, -margin, -margin},
                                       s.tick_ms, 1u << 20});
  // Rule 1's desired next location of another drone is the next cell it holds in the lock table, checked
  // by the actor's CAS; the sinks get no separate intent source.
  cep::PredictionSinks sinks(stage, nullptr);
  agents::NavigationParams params = s.navigation;
  params.use_hazards = config.hazards;
  params.use_locks = config.locks;
  agents::Navigator navigator(params, locks);
  Auditor auditor(s, world);

  const std::size_t n = s.starts.size();
  std::vector<agents::DroneState> drones(n);
  std::vector<Cell> positions(n), before(n);
  std::vector<bool> flying(n, true);
  std::vector<std::int64_t> arrived_at(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    agents::DroneState& d = drones[i];
    d.id = static_cast<lockgrid::DroneId>(i);
    d.name = static_cast<cep::NameId>(i);
    d.position = s.starts[i];
    d.destination = s.destinations[i];
    d.rng.seed(s.seed * 0x100000001B3ull + i);
    if (!navigator.take_off(d)) throw ScenarioError(s.name + ": drones[" + std::to_string(i) + "].start is held at takeoff");
    positions[i] = d.position;
    if (d.position == d.destination) arrived_at[i] = 0;
  }

  const unsigned threads = std::max(1u, config.threads);
  tbb::task_arena arena(static_cast<int>(threads));
  std::vector<std::vector<std::size_t>> regions(threads);
  std::mt19937_64 order_rng(s.seed ^ 0x0D0E0F);
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  auto producer = stage.queue().make_producer();
  std::vector<cep::Event> events;
  RunMetrics m;
  std::uint32_t tick = 0;
  auto crash = [&](const std::vector<std::size_t>& who) {
    for (std::size_t d : who) {
      if (!flying[d]) continue;
      flying[d] = false;
      navigator.remove(drones[d]);  // a crashed drone leaves the mission
    }
  };
  auto done = [&] {
    for (std::size_t i = 0; i < n; ++i) {
      if (flying[i] && arrived_at[i] < 0) return false;
    }
    return true;
  };

  for (; tick < s.max_ticks && !done(); ++tick) {
    // (1) Moving obstacles step; a bird stepping into a drone is a collision. Birds first move at tick 1:
    // tick 0 is takeoff, when the drones sense their surroundings before anything has moved.
    if (tick > 0) world.step_birds(tick);
    crash(auditor.after_birds(positions, flying));
    // (2) Sensing.
    events.clear();
    world.sense(tick, positions, flying, config.sensing, events);
    producer.push_bulk(events.data(), events.size());
    // (3) CEP: the tick's events, the predictions, the hazards snapshot the actors read.
    stage.process_tick(tick);
    sinks.publish();
    const std::shared_ptr<const cep::HazardSnapshot> hazards = sinks.current();
    // (4) The actors decide, lock and move.
    before = positions;
    if (config.mode == RunMode::deterministic) {
      std::shuffle(order.begin(), order.end(), order_rng);
      for (std::size_t i : order) {
        if (flying[i]) navigator.step(drones[i], hazards.get());
      }
    } else {
      for (auto& r : regions) r.clear();
      for (std::size_t i = 0; i < n; ++i) {
        if (flying[i]) regions[static_cast<std::size_t>(positions[i].x) * threads / s.x].push_back(i);
      }
      // One task per region, run on the arena's workers (a task runs on one worker, so the actors of a
      // region share a worker and its cache within the tick). task_group rather than parallel_for: its
      // hand-offs are the two that TaskHandOff states for ThreadSanitizer; parallel_for's internal tree of
      // nodes is synchronized inside the uninstrumented library and would be reported.
      arena.execute([&] {
        tbb::task_group group;
        for (std::size_t r = 0; r < regions.size(); ++r) {
          if (regions[r].empty()) continue;
          TaskHandOff::before_spawn();
          group.run([&, r] {
            TaskHandOff::task_begins();
            const std::vector<std::size_t>& region = regions[r];  // the captures, copied while paused
            agents::Navigator& nav = navigator;
            std::vector<agents::DroneState>& states = drones;
            const cep::HazardSnapshot* snapshot = hazards.get();
            TaskHandOff::closure_read();
            for (std::size_t i : region) nav.step(states[i], snapshot);
            TaskHandOff::task_ends();
          });
        }
        group.wait();
      });
      TaskHandOff::after_wait();
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (!flying[i] || !drones[i].moving) continue;
      navigator.complete_move(drones[i]);  // moved: release the previous cell
      positions[i] = drones[i].position;
    }
    // (5) The auditor.
    crash(auditor.after_drones(before, positions, flying));
    if (config.locks) auditor.check_locks(locks, positions, flying);
    auditor.detections(positions, flying);
    for (std::size_t i = 0; i < n; ++i) {
      if (flying[i] && arrived_at[i] < 0 && positions[i] == s.destinations[i]) arrived_at[i] = tick + 1;
    }
    if (config.trajectories) write_trajectory(*config.trajectories, tick, positions, flying, world);
  }
  const auto finished = std::chrono::steady_clock::now();

  m.scenario = s.name;
  m.seed = s.seed;
  m.mode = config.mode;
  m.threads = threads;
  m.drones = static_cast<std::uint32_t>(n);
  m.ticks = tick;
  double moves = 0, lb = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const agents::DroneState& d = drones[i];
    m.ahc += static_cast<double>(d.hovers);
    m.abc += static_cast<double>(d.backtrack_episodes);
    m.cat_ticks += static_cast<double>(d.avoidance_ticks);
    if (arrived_at[i] < 0 || !flying[i]) continue;
    ++m.arrived;
    moves += static_cast<double>(d.moves);
    m.llr = std::max<std::uint64_t>(m.llr, d.moves);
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
  m.events = stage.counters().drained;
  m.matches = stage.counters().matches;
  m.t_ms = std::chrono::duration<double, std::milli>(finished - started).count();
  return m;
}

}  // namespace swarmgrid::runtime
