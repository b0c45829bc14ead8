#pragma once
// ReferenceEvaluator: a brute-force evaluator of one parsed query, exactly the EPL semantics of the stage
// (stage.hpp, DESIGN.md) and nothing clever: one plain vector per stream item (windows are not shared,
// not indexed), expiry by scanning, and a nested loop that evaluates the whole where clause on every
// candidate pair. It exists to be compared with CepStage (tests/cep_differential_test.cpp) and measured
// against it (bench/bench_cep.cpp). It shares the parser and the expression evaluator with the stage, not
// the windows, the admission rules or the join.
//
// Not thread-safe; one thread.

#include <cstdint>
#include <span>
#include <vector>

#include "swarmgrid/cep/epl.hpp"
#include "swarmgrid/cep/stage.hpp"

namespace swarmgrid::cep {

struct ReferenceMatch {
  Event a;
  Event b;  // default (all zero) for a one-stream query
  bool has_b = false;
};

class ReferenceEvaluator {
 public:
  ReferenceEvaluator(const StageConfig& config, Query query);

  // Tick t with these events (unfiltered: the same admission rules as the stage apply). Returns the
  // tick's matches.
  std::vector<ReferenceMatch> process_tick(Tick t, std::span<const Event> events);
  // Puts these events (all of tick t, already clean) into the windows as arrivals at t, without matching
  // them: a quick way to bring the windows to a steady state for a benchmark. Ticks passed to later
  // process_tick calls must be greater.
  void prime(Tick t, std::span<const Event> events);
  const Query& query() const noexcept { return query_; }

 private:
  struct Entry {
    Event event;
    std::uint64_t uid;
  };
  StageConfig config_;
  Query query_;
  std::vector<std::vector<Entry>> windows_;  // one per stream item
  std::vector<Event> held_;                  // early events
  std::vector<std::vector<Tick>> seen_;      // per stream type, per name: tick + 1 last admitted
  std::uint64_t next_uid_ = 1;
};

}  // namespace swarmgrid::cep
