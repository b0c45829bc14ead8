#include "swarmgrid/runtime/swarm.hpp"

#include <algorithm>
#include <chrono>
#include <numeric>
#include <stdexcept>

#include <oneapi/tbb/task_arena.h>
#include <oneapi/tbb/task_group.h>

#include "swarmgrid/agents/draws.hpp"
#include "swarmgrid/cep/prediction.hpp"

#if defined(SWARMGRID_TSAN)
#include <sanitizer/tsan_interface.h>
// In the TSan runtime, not declared by GCC 12's <sanitizer/tsan_interface.h>: pause and resume the recording
// of the calling thread's memory accesses.
extern "C" void __tsan_ignore_thread_begin();
extern "C" void __tsan_ignore_thread_end();
#endif

namespace swarmgrid::runtime {

namespace {

// oneTBB is not instrumented, so ThreadSanitizer cannot see that a worker starts a task after the spawning
// thread prepared it, nor that wait() returns after the task finished (docs/toolchain.md).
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

}  // namespace

struct Swarm::Impl {
  SwarmConfig config;
  lockgrid::LockGrid locks;
  cep::CepStage stage;
  // Rule 1's desired next location of another drone is the next cell it holds in the lock table, checked
  // by the actor's CAS; the sinks get no separate intent source.
  cep::PredictionSinks sinks;
  agents::Navigator navigator;
  std::vector<agents::DroneState> drones;
  std::vector<bool> active;
  std::vector<Decision> decisions;
  tbb::task_arena arena;
  std::vector<std::vector<std::size_t>> regions;
  // Deterministic mode: (priority, drone) of the tick, highest priority first.
  std::vector<std::pair<std::uint64_t, std::size_t>> order;
  SwarmPhaseTimes times;

  static cep::StageConfig stage_config(const SwarmConfig& c) {
    const std::int32_t m = c.margin;
    return {{static_cast<std::int32_t>(c.x) + 2 * m, static_cast<std::int32_t>(c.y) + 2 * m, static_cast<std::int32_t>(c.z) + 2 * m, -m, -m, -m},
            c.tick_ms,
            c.queue_capacity};
  }

  explicit Impl(const SwarmConfig& c)
      : config(c),
        locks(lockgrid::GridShape(c.x, c.y, c.z)),
        stage(stage_config(c)),
        sinks(stage, nullptr),
        navigator(c.navigation, locks),
        arena(static_cast<int>(std::max(1u, c.threads))),
        regions(std::max(1u, c.threads)) {}
};

Swarm::Swarm(const SwarmConfig& config) : impl_(std::make_unique<Impl>(config)) {}
Swarm::~Swarm() = default;

lockgrid::DroneId Swarm::add_drone(const lockgrid::Cell& start, const lockgrid::Cell& destination) {
  Impl& s = *impl_;
  const auto id = static_cast<lockgrid::DroneId>(s.drones.size());
  (void)s.locks.shape().index_of(destination);  // throws for a destination outside the zone
  agents::DroneState d;
  d.id = id;
  d.name = id;
  d.position = start;
  d.destination = destination;
  d.key = agents::hash_words(s.config.seed, id);
  if (!s.navigator.take_off(d)) {
    throw lockgrid::ProtocolError("drone " + std::to_string(id) + ": its start " + lockgrid::to_string(start) + " is held");
  }
  s.drones.push_back(std::move(d));
  s.active.push_back(true);
  s.decisions.emplace_back();
  return id;
}

cep::EventQueue& Swarm::events() noexcept { return impl_->stage.queue(); }

std::span<const Decision> Swarm::decide(cep::Tick t) {
  Impl& s = *impl_;
  using Clock = std::chrono::steady_clock;
  const auto ns = [](Clock::duration d) { return std::chrono::duration<double, std::nano>(d).count(); };
  // The CEP stage: the tick's events, the predictions, the hazards the actors read.
  const auto started = Clock::now();
  s.stage.process_tick(t);
  const auto processed = Clock::now();
  s.sinks.publish();
  const auto published = Clock::now();
  s.times.cep_ns += ns(processed - started);
  s.times.sinks_ns += ns(published - processed);
  const std::shared_ptr<const cep::HazardSnapshot> hazards = s.sinks.current();
  std::vector<agents::StepResult> results(s.drones.size());
  if (s.config.mode == RunMode::deterministic) {
    // Every drone decides after the drones of higher priority, hash(seed, t, drone): a pure function of
    // what it is about, so the order does not depend on the threads (DESIGN.md).
    s.order.clear();
    for (std::size_t i = 0; i < s.drones.size(); ++i) {
      if (s.active[i]) s.order.push_back({agents::hash_words(s.config.seed, t, i), i});
    }
    std::sort(s.order.begin(), s.order.end(), std::greater<>());
    for (const auto& [priority, i] : s.order) results[i] = s.navigator.step(s.drones[i], hazards.get(), t);
  } else {
    const std::size_t n_regions = s.regions.size();
    for (auto& r : s.regions) r.clear();
    for (std::size_t i = 0; i < s.drones.size(); ++i) {
      if (s.active[i]) s.regions[static_cast<std::size_t>(s.drones[i].position.x) * n_regions / s.config.x].push_back(i);
    }
    // One task per region, run on the arena's workers (a task runs on one worker, so the actors of a
    // region share a worker and its cache within the tick). task_group rather than parallel_for: its
    // hand-offs are the ones TaskHandOff states for ThreadSanitizer; parallel_for's internal tree of nodes
    // is synchronized inside the uninstrumented library and would be reported.
    s.arena.execute([&] {
      tbb::task_group group;
      for (std::size_t r = 0; r < n_regions; ++r) {
        if (s.regions[r].empty()) continue;
        TaskHandOff::before_spawn();
        group.run([&, r] {
          TaskHandOff::task_begins();
          const std::vector<std::size_t>& region = s.regions[r];  // the captures, copied while paused
          agents::Navigator& nav = s.navigator;
          std::vector<agents::DroneState>& states = s.drones;
          std::vector<agents::StepResult>& out = results;
          const cep::HazardSnapshot* snapshot = hazards.get();
          TaskHandOff::closure_read();
          for (std::size_t i : region) out[i] = nav.step(states[i], snapshot, t);
          TaskHandOff::task_ends();
        });
      }
      group.wait();
    });
    TaskHandOff::after_wait();
  }
  for (std::size_t i = 0; i < s.drones.size(); ++i) {
    Decision& d = s.decisions[i];
    if (!s.active[i]) {
      d = {Decision::Kind::removed, s.drones[i].position, agents::Reason::none};
    } else if (results[i].action == agents::Action::move) {
      d = {Decision::Kind::move, s.drones[i].next, results[i].reason};
    } else {
      d = {results[i].action == agents::Action::arrived ? Decision::Kind::arrived : Decision::Kind::hover,
           s.drones[i].position, agents::Reason::none};
    }
  }
  s.times.actors_ns += ns(Clock::now() - published);
  return s.decisions;
}

void Swarm::moved() {
  Impl& s = *impl_;
  const auto started = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < s.drones.size(); ++i) {
    if (s.active[i] && s.drones[i].moving) s.navigator.complete_move(s.drones[i]);  // release the previous cell
  }
  s.times.release_ns += std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - started).count();
}

void Swarm::set_destination(lockgrid::DroneId d, const lockgrid::Cell& destination) {
  Impl& s = *impl_;
  if (d >= s.drones.size()) throw std::out_of_range("no drone " + std::to_string(d));
  (void)s.locks.shape().index_of(destination);  // throws for a cell outside the zone
  s.navigator.retarget(s.drones[d], destination);
}

void Swarm::remove_drone(lockgrid::DroneId d) {
  Impl& s = *impl_;
  if (d >= s.drones.size()) throw std::out_of_range("no drone " + std::to_string(d));
  if (!s.active[d]) return;
  s.active[d] = false;
  s.navigator.remove(s.drones[d]);
}

std::size_t Swarm::size() const noexcept { return impl_->drones.size(); }
const agents::DroneState& Swarm::drone(lockgrid::DroneId d) const { return impl_->drones.at(d); }
const lockgrid::LockGrid& Swarm::locks() const noexcept { return impl_->locks; }
const cep::CepStage& Swarm::stage() const noexcept { return impl_->stage; }
const SwarmPhaseTimes& Swarm::phase_times() const noexcept { return impl_->times; }

}  // namespace swarmgrid::runtime
