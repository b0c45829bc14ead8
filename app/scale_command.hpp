#pragma once
// `swarmgrid scale`: the throughput scaling run (docs/scaling.md).
//
//   swarmgrid scale [--drones 1000,10000,100000,1000000] [--threads 1,2] [--ticks 100] [--warmup 20]
//                   [--seed 1] [--mode concurrent|deterministic] [--scenario FILE] [--phases] [--out DIR]
//
// Each (drones, threads) case runs in a child process of its own (fork), so that the peak RSS the parent
// reads back (wait4) is that case's alone, and a second child measures the raw CAS rate of a lock table of
// the same zone on as many workers. Printed as a table; scale.csv and scale.json in --out with the
// version, CPU model, scan kernel, huge pages, seed, mode and threads (bench/plot_scale.py draws
// scale.png from scale.csv). Exit 3 if a case had a lock violation or a drone-drone collision, 2 on bad
// input or a failed case (its error named, no output written).

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "swarmgrid/approaches/registry.hpp"

namespace swarmgrid::app {

struct ScaleOptions {
  std::vector<std::size_t> drones{1000, 10000, 100000, 1000000};
  std::vector<unsigned> threads{1, 2};
  std::uint32_t ticks = 100;
  std::uint32_t warmup = 20;
  std::uint64_t seed = 1;
  std::string mode = "concurrent";
  std::string scenario;
  bool phases_only = false;
  std::string out = "out/scale";
  std::uint64_t cas_ops = 4000000;  // acquire/release pairs per worker in the raw CAS measurement
  std::string faults;               // --fault (runtime/faults.hpp)
  std::uint64_t max_memory_mib = runtime::kDefaultMaxMemory >> 20;
};

// Adds the subcommand to `app`, its options bound to `o`.
CLI::App* add_scale_command(CLI::App& app, ScaleOptions& o);

// Runs every case (see the file comment); returns the exit code.
int run_scale(const ScaleOptions& o, const approaches::Registry& registry);

}  // namespace swarmgrid::app
