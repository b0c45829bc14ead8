#pragma once
// ShardPlan: the CEP stage sharded by slabs of z, one stage per shard (DESIGN.md "Regions").
//
// Shard i OWNS the planes [own_z0, own_z1) of the zone (the first and last shards also the zone's margin
// below and above) and its stage WATCHES a zone grown by a halo of `reach` planes on both sides (clipped to
// the whole zone), where reach is the largest distance between a match's two events over the queries
// (QueryPlan::reach: 2 cells for the paper's). Its zone's lower corner lies on the whole zone's grid of
// 4x4x4 blocks, so a shard orders its events by the same block grid as one stage over the whole zone.
//
// route() gives each event to every shard that watches its plane. So for every event an owned plane holds,
// its shard holds every event within reach of it: a query's matches whose first event lies in the shard's
// owned planes are exactly those of one stage over the whole zone (for windows over time; a std:unique
// window's replacements depend on what else the stage holds), and so are the prediction sinks' hazards of
// the drones there. tests/cep_sharded_test.cpp compares both, per query and tick, with one stage.
//
// An event outside the whole zone goes to the shard owning its clamped plane, so that it is counted
// out_of_range once.

#include <cstdint>
#include <span>
#include <vector>

#include "swarmgrid/cep/events.hpp"
#include "swarmgrid/cep/stage.hpp"

namespace swarmgrid::cep {

struct Shard {
  Zone zone;                       // what its stage watches: the owned planes and the halo
  std::int32_t own_z0 = 0, own_z1 = 0;  // the planes it owns, [own_z0, own_z1)
};

class ShardPlan {
 public:
  // `cuts`: the first owned plane of shards 1, 2, ... (increasing, strictly inside the zone's planes);
  // `reach`: the halo depth (>= 0). Throws std::invalid_argument otherwise.
  ShardPlan(const Zone& zone, const std::vector<std::int32_t>& cuts, std::int32_t reach);

  std::size_t size() const noexcept { return shards_.size(); }
  const Shard& shard(std::size_t i) const noexcept { return shards_[i]; }
  // The shard that owns plane z (clamped into the zone).
  std::size_t owner_of(std::int32_t z) const noexcept;
  // Appends each event to out[i] for every shard i that watches it (out is resized to size()).
  void route(std::span<const Event> events, std::vector<std::vector<Event>>& out) const;
  // The largest reach of a stage's queries (QueryPlan::reach); throws std::invalid_argument naming the
  // query if one is unbounded (a general plan cannot be sharded by distance).
  static std::int32_t reach_of(const CepStage& stage, std::size_t queries);

 private:
  Zone zone_;
  std::vector<Shard> shards_;
};

}  // namespace swarmgrid::cep
