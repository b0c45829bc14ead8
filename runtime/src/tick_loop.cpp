// The tick loop (tick_loop.hpp).
#include "swarmgrid/runtime/tick_loop.hpp"

#include <chrono>
#include <thread>

#include "swarmgrid/runtime/auditor.hpp"
#include "swarmgrid/runtime/recording.hpp"
#include "swarmgrid/runtime/world.hpp"

namespace swarmgrid::runtime {

const char* to_string(RunMode m) noexcept { return m == RunMode::concurrent ? "concurrent" : "deterministic"; }

// The loop's tallies (metrics.hpp): a move when a drone's cell changed, a hover when it stayed away from
// its destination. T runs from before the World is built to the last tick, the pilot's set-up included.
RunMetrics fly(const Scenario& s, const RunConfig& config, const std::function<std::unique_ptr<Pilot>()>& make_pilot) {
  const auto started = std::chrono::steady_clock::now();
  World world(s);
  Auditor auditor(s, world);
  const std::unique_ptr<Pilot> owned = make_pilot();
  Pilot& pilot = *owned;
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
    if (config.trajectories) write_recording_tick(*config.trajectories, tick, positions, shown, world);
  }
  const auto finished = std::chrono::steady_clock::now();
  m.mode = RunMode::deterministic;
  m.threads = 1;
  pilot.finish(m);
  finish_metrics(m, s, tallies, pilot.own_counts(n), arrived_at, flying, auditor, tick);
  m.t_ms = std::chrono::duration<double, std::milli>(finished - started - waited).count();
  return m;
}

}  // namespace swarmgrid::runtime
