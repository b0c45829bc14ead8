// The CEP stage sharded by slabs of z (shards.hpp).
#include "swarmgrid/cep/shards.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace swarmgrid::cep {

namespace {

constexpr std::int32_t kBlock = 4;  // the stage's block side (stage.hpp, step 3)

// The largest multiple of kBlock, counted from `origin`, that is at most v.
std::int32_t floor_to_block(std::int32_t v, std::int32_t origin) {
  const std::int32_t d = v - origin;
  return origin + (d >= 0 ? d / kBlock : -((-d + kBlock - 1) / kBlock)) * kBlock;
}

}  // namespace

ShardPlan::ShardPlan(const Zone& zone, const std::vector<std::int32_t>& cuts, std::int32_t reach) : zone_(zone) {
  if (reach < 0) throw std::invalid_argument("shard plan: reach " + std::to_string(reach) + " is negative");
  const std::int32_t lo = zone.z0, hi = zone.z0 + zone.z;
  std::int32_t previous = lo;
  for (std::int32_t cut : cuts) {
    if (cut <= previous || cut >= hi) {
      throw std::invalid_argument("shard plan: cut at plane " + std::to_string(cut) + " is not increasing inside the zone's planes [" +
                                  std::to_string(lo) + ", " + std::to_string(hi) + ")");
    }
    previous = cut;
  }
  std::vector<std::int32_t> starts{lo};
  starts.insert(starts.end(), cuts.begin(), cuts.end());
  for (std::size_t i = 0; i < starts.size(); ++i) {
    Shard s;
    s.own_z0 = starts[i];
    s.own_z1 = i + 1 < starts.size() ? starts[i + 1] : hi;
    const std::int32_t from = std::max(lo, floor_to_block(s.own_z0 - reach, lo));
    const std::int32_t to = std::min(hi, s.own_z1 + reach);
    s.zone = zone;
    s.zone.z0 = from;
    s.zone.z = to - from;
    shards_.push_back(s);
  }
}

std::size_t ShardPlan::owner_of(std::int32_t z) const noexcept {
  // The last shard whose first owned plane is at most z (the first one for a plane below the zone).
  std::size_t i = 0;
  while (i + 1 < shards_.size() && shards_[i + 1].own_z0 <= z) ++i;
  return i;
}

void ShardPlan::route(std::span<const Event> events, std::vector<std::vector<Event>>& out) const {
  out.resize(shards_.size());
  for (const Event& e : events) {
    if (!zone_.contains(e.x, e.y, e.z)) {
      out[owner_of(e.z)].push_back(e);  // counted out_of_range there, once
      continue;
    }
    // The shards watching plane e.z are consecutive: from its owner down and up while the halo holds it.
    const std::size_t own = owner_of(e.z);
    out[own].push_back(e);
    for (std::size_t i = own; i-- > 0 && shards_[i].zone.z0 + shards_[i].zone.z > e.z;) out[i].push_back(e);
    for (std::size_t i = own + 1; i < shards_.size() && shards_[i].zone.z0 <= e.z; ++i) out[i].push_back(e);
  }
}

std::int32_t ShardPlan::reach_of(const CepStage& stage, std::size_t queries) {
  std::int32_t reach = 0;
  for (std::size_t q = 0; q < queries; ++q) {
    const QueryPlan& p = stage.plan(static_cast<QueryId>(q));
    if (p.reach < 0) throw std::invalid_argument("shard plan: query " + std::to_string(q) + " (" + p.description + ") has no bounded reach");
    reach = std::max(reach, p.reach);
  }
  return reach;
}

}  // namespace swarmgrid::cep
