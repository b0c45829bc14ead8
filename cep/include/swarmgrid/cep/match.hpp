#pragma once
// Match: what a query's sink receives for each match of the stage (stage.hpp, MatchBatch).

#include "swarmgrid/cep/events.hpp"

namespace swarmgrid::cep {

// One match: one event per stream item of the query (b is null for a one-stream query). The pointers are
// valid during the sink call only (a call made while the tick's arrivals are being matched included: the
// windows do not move during a tick).
struct Match {
  const Event* a = nullptr;
  const Event* b = nullptr;
};

}  // namespace swarmgrid::cep
