#pragma once
// KnownObstacleFeed: every static obstacle the CEP stage is told of, as it arrives, for the permanent
// known-obstacle map of the agents' side.
//
// Rule 2 (prediction.hpp) turns an SObsEvent into a hazard only for the drones near it, and only while its
// 1-hour window holds it. What a drone knows of the map is more than that: an obstacle once reported stays
// an obstacle (static obstacles do not move), and every drone may steer around it, near it or not. The
// feed is the sink of a one-stream query over SObsEvent (query_text(); a one-stream query's sink gets one
// match per arrival, in the stage's processing order), so the knowledge still comes through the CEP stage,
// as in the paper, and the stage's admission (its zone, its duplicates and late events) applies to it.
//
// fresh(t) is the cells first reported in tick t, in processing order (a cell reported by two events of
// one tick appears twice): the agents' side adds them to its map, which does not forget.
//
// THREAD SAFETY: as the stage's sinks: the sink runs on the thread calling process_tick; fresh() is read
// by that thread, or by another after it (the caller's hand-off orders them).

#include <span>
#include <string_view>
#include <vector>

#include "swarmgrid/cep/prediction.hpp"
#include "swarmgrid/cep/stage.hpp"

namespace swarmgrid::cep {

class KnownObstacleFeed {
 public:
  // Registers query_text() on `stage` with this object as its sink; the stage must outlive it.
  explicit KnownObstacleFeed(CepStage& stage);

  static std::string_view query_text() noexcept;

  // The cells of the SObsEvents that arrived in tick t (empty if the last tick processed was not t).
  std::span<const CellXYZ> fresh(Tick t) const noexcept;

 private:
  std::vector<CellXYZ> fresh_;
  Tick tick_ = 0;
};

}  // namespace swarmgrid::cep
