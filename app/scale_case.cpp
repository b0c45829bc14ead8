// One case of `swarmgrid scale`, measured in its own process (scale_case.hpp).
#include "scale_case.hpp"

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "swarmgrid/agents/draws.hpp"
#include "swarmgrid/lockgrid/lock_grid.hpp"
#include "swarmgrid/runtime/scale_workload.hpp"

namespace swarmgrid::app {

runtime::Scenario scale_scenario(const ScaleCase& c) {
  const std::uint32_t ticks = c.warmup + c.ticks;
  if (c.scenario_file.empty()) return runtime::scale_workload(c.drones, c.seed, ticks);
  runtime::Scenario s = runtime::load_scenario(c.scenario_file);
  s.lifelong = true;
  s.max_ticks = ticks;
  s.seed = c.seed;
  return s;
}

nlohmann::json measure_run(const ScaleCase& c, const approaches::Registry& registry) {
  const runtime::Scenario s = scale_scenario(c);
  runtime::check_memory(s, s.name, c.max_memory);  // refused before the run allocates
  runtime::TickPhaseTimes phases;
  runtime::RunConfig config;
  config.mode = c.mode;
  config.threads = c.threads;
  config.phases = &phases;
  config.warmup_ticks = c.warmup;
  config.faults = c.faults;
  const runtime::RunMetrics m = approaches::run(registry.find("proposed"), s, config);
  const double dt = static_cast<double>(phases.drone_ticks);
  auto per = [&](double ns) { return dt > 0 ? ns / dt : 0.0; };
  const double seconds = phases.total_ns() * 1e-9;
  const double cep_seconds = phases.cep_ns * 1e-9;
  return {{"drones", s.starts.size()},
          {"threads", c.threads},
          {"zone", {s.x, s.y, s.z}},
          {"cells", s.shape().cell_count()},
          {"static_obstacles", s.static_obstacles.size()},
          {"birds", s.birds.count},
          {"ticks", phases.ticks},
          {"warmup", c.warmup},
          {"drone_ticks", phases.drone_ticks},
          {"seconds", seconds},
          {"drone_ticks_per_s", seconds > 0 ? dt / seconds : 0.0},
          {"ns_per_drone_tick",
           {{"birds", per(phases.birds_ns)},
            {"sensing", per(phases.sensing_ns)},
            {"cep", per(phases.cep_ns)},
            {"sinks", per(phases.sinks_ns)},
            {"decide_move", per(phases.actors_ns)},
            {"audit", per(phases.audit_ns)},
            {"total", per(phases.total_ns())}}},
          {"stage",
           {{"events", phases.stage.events},
            {"matches", phases.stage.matches},
            {"refused", phases.stage.refused},
            {"events_per_s", cep_seconds > 0 ? static_cast<double>(phases.stage.events) / cep_seconds : 0.0},
            {"matches_per_s", cep_seconds > 0 ? static_cast<double>(phases.stage.matches) / cep_seconds : 0.0}}},
          {"arrivals", phases.arrivals},
          {"nc", m.nc},
          {"u2uc", m.u2uc},
          {"soc", m.soc},
          {"moc", m.moc},
          {"lock_violations", m.lock_violations},
          {"faults", {{"plan", m.faults}, {"injected", m.injected.total()}, {"failed", m.failed}, {"late", m.late},
                      {"duplicates", m.duplicates}, {"out_of_range", m.out_of_range}}}};
}

nlohmann::json measure_cas(const ScaleCase& c, std::uint64_t ops) {
  const std::uint32_t side = c.scenario_file.empty() ? runtime::scale_zone_side(c.drones) : 0;
  const lockgrid::GridShape shape = c.scenario_file.empty() ? lockgrid::GridShape(side, side, side) : runtime::load_scenario(c.scenario_file).shape();
  lockgrid::LockGrid locks(shape);
  const unsigned workers = std::max(1u, c.threads);
  std::atomic<unsigned> ready{0};
  std::atomic<bool> go{false};
  std::vector<double> seconds(workers, 0);
  std::vector<std::thread> pool;
  for (unsigned w = 0; w < workers; ++w) {
    pool.emplace_back([&, w] {
      // The worker's tile: the slab of z from z0 to z1 (exclusive), contiguous in the table (x varies
      // fastest), so that two workers share a cache line only at the slab border; its cells drawn from
      // hash(seed, w, i).
      const std::uint32_t z0 = shape.z() * w / workers, z1 = std::max(z0 + 1, shape.z() * (w + 1) / workers);
      const std::uint64_t plane = std::uint64_t{shape.x()} * shape.y();
      const std::uint64_t span = std::uint64_t{z1 - z0} * plane;
      const auto id = static_cast<lockgrid::DroneId>(w);
      ready.fetch_add(1, std::memory_order_acq_rel);  // acq_rel: the start barrier, no data handed over
      while (!go.load(std::memory_order_acquire)) std::this_thread::yield();
      const auto t0 = std::chrono::steady_clock::now();
      for (std::uint64_t i = 0; i < ops; ++i) {
        const auto k = static_cast<lockgrid::CellIndex>(z0 * plane + agents::hash_words(c.seed, w, i) % span);
        if (locks.try_acquire(k, id).acquired) (void)locks.release(k, id);
      }
      seconds[w] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    });
  }
  // acquire: pairs with the workers' acq_rel increments (the start barrier; no data handed over).
  while (ready.load(std::memory_order_acquire) < workers) std::this_thread::yield();
  go.store(true, std::memory_order_release);  // release: pairs with the workers' acquire load of `go`
  for (std::thread& t : pool) t.join();
  double slowest = 0;
  for (double t : seconds) slowest = std::max(slowest, t);
  return {{"cas_pairs_per_s", slowest > 0 ? static_cast<double>(ops) * workers / slowest : 0.0}};
}

}  // namespace swarmgrid::app
