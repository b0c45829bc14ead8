#pragma once
// Where a run's ticks spend their time, phase by phase (DESIGN.md "Time"), over the measured ticks: those
// from RunConfig::warmup_ticks on. Filled by the tick loop when RunConfig::phases points here; read by
// `swarmgrid scale` (docs/scaling.md).
//
// Nanoseconds of steady_clock, summed over the measured ticks. The loop reads the clock between phases
// (eight times a tick) and the approach splits its own decide() (PilotCosts): negligible beside a tick's
// work at the sizes this is for.

#include <cstdint>

namespace swarmgrid::runtime {

// What an approach measures inside its own decide(), summed from the run's start (the loop takes the
// difference over the measured ticks). An approach without a CEP stage reports zeros.
struct PilotCosts {
  double cep_ns = 0;          // the CEP stage's tick (drain, admit, windows, matches)
  double sinks_ns = 0;        // the prediction sinks' hazard snapshot
  std::uint64_t events = 0;   // events drained by the stage
  std::uint64_t matches = 0;  // matches of every query
  std::uint64_t refused = 0;  // events the ingest queue refused (full): lost, so this must stay 0
};

struct TickPhaseTimes {
  std::uint32_t ticks = 0;         // measured ticks
  std::uint64_t drone_ticks = 0;   // sum over the measured ticks of the drones flying when each began
  std::uint64_t arrivals = 0;      // destinations reached in the measured ticks (lifelong: each one retargets)
  double birds_ns = 0;             // (1) the birds step, and their collisions with drones
  double sensing_ns = 0;           // (2) sensing, and the events pushed to the approach
  double cep_ns = 0;               // (3) the CEP stage (PilotCosts)
  double sinks_ns = 0;             // (3) the prediction sinks (PilotCosts)
  double actors_ns = 0;            // (4) the rest of the approach's decide, the moves, the cells released
  double audit_ns = 0;             // (5) collisions, the approach's invariants (locks), detections, arrivals
  PilotCosts stage;                // the approach's counts over the measured ticks (ns fields: as above)
  double total_ns() const noexcept { return birds_ns + sensing_ns + cep_ns + sinks_ns + actors_ns + audit_ns; }
};

}  // namespace swarmgrid::runtime
