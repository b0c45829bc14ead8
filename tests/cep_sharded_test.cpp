// The CEP stage sharded by slabs of z (cep/shards.hpp) against one stage over the whole zone: for 1, 2, 3
// and 7 shards, per query and tick, the multiset of matches whose first event lies in a shard's owned
// planes, over all shards, is the whole stage's; and every drone's hazards, read from the shard that owns
// its plane, are the whole stage's. Seeded swarms of drones and birds random-walk across the shard borders
// every tick, static obstacles are reported over the first ticks, and the run outlasts the windows.

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <random>
#include <tuple>
#include <vector>

#include "swarmgrid/cep/prediction.hpp"
#include "swarmgrid/cep/shards.hpp"
#include "swarmgrid/testing/seed.hpp"

namespace swarmgrid::cep {
namespace {

using MatchKey = std::tuple<NameId, Tick, std::int32_t, std::int32_t, std::int32_t, NameId, Tick, std::int32_t, std::int32_t, std::int32_t>;

// A stage with the prediction sinks and the paper's three queries again, recording their matches of the
// current tick (kept: those whose first event passes `keep`).
struct Instance {
  std::unique_ptr<CepStage> stage;
  std::unique_ptr<PredictionSinks> sinks;
  std::vector<std::vector<MatchKey>> matches = std::vector<std::vector<MatchKey>>(3);  // per query, this tick
  std::int32_t own_z0 = INT32_MIN, own_z1 = INT32_MAX;

  explicit Instance(const Zone& zone) {
    stage = std::make_unique<CepStage>(StageConfig{zone, 50, 1u << 16});
    sinks = std::make_unique<PredictionSinks>(*stage, nullptr);
    for (int listing = 1; listing <= 3; ++listing) {
      auto& out = matches[static_cast<std::size_t>(listing - 1)];
      stage->add_query(parse_epl(paper_query_text(listing)), [&out, this](const MatchBatch& batch) {
        for (const Match& m : batch.matches()) {
          if (m.a->z < own_z0 || m.a->z >= own_z1) continue;  // another shard's
          out.emplace_back(m.a->name, m.a->tick, m.a->x, m.a->y, m.a->z, m.b->name, m.b->tick, m.b->x, m.b->y, m.b->z);
        }
      });
    }
  }
  void tick(Tick t, std::span<const Event> events) {
    for (auto& m : matches) m.clear();
    stage->process_tick(t, events);
    sinks->publish();
  }
};

struct Walker {
  NameId name;
  std::int32_t x, y, z;
};

void compare(std::size_t shards, std::uint64_t seed) {
  SCOPED_TRACE(std::to_string(shards) + " shards");
  const Zone zone{12, 10, 30, -2, -2, -2};
  Instance whole(zone);
  // Cuts as even as the planes allow.
  std::vector<std::int32_t> cuts;
  for (std::size_t i = 1; i < shards; ++i) cuts.push_back(zone.z0 + static_cast<std::int32_t>(i * static_cast<std::size_t>(zone.z) / shards));
  const ShardPlan plan(zone, cuts, ShardPlan::reach_of(*whole.stage, 6));
  ASSERT_EQ(plan.size(), shards);
  ASSERT_EQ(ShardPlan::reach_of(*whole.stage, 6), 2);
  std::vector<std::unique_ptr<Instance>> parts;
  for (std::size_t i = 0; i < shards; ++i) {
    parts.push_back(std::make_unique<Instance>(plan.shard(i).zone));
    parts.back()->own_z0 = i == 0 ? INT32_MIN : plan.shard(i).own_z0;
    parts.back()->own_z1 = i + 1 == shards ? INT32_MAX : plan.shard(i).own_z1;
  }
  std::mt19937_64 rng(seed);
  auto place = [&](NameId n) {
    return Walker{n, static_cast<std::int32_t>(rng() % 12) - 2, static_cast<std::int32_t>(rng() % 10) - 2, static_cast<std::int32_t>(rng() % 30) - 2};
  };
  std::vector<Walker> drones, birds, statics;
  for (NameId n = 0; n < 160; ++n) drones.push_back(place(n));
  for (NameId n = 0; n < 40; ++n) birds.push_back(place(n));
  for (NameId n = 0; n < 60; ++n) statics.push_back(place(n));
  auto step = [&](Walker& w) {
    const int axis = static_cast<int>(rng() % 3);
    const int dir = rng() % 2 ? 1 : -1;
    std::int32_t& v = axis == 0 ? w.x : axis == 1 ? w.y : w.z;
    const std::int32_t lo = -2, hi = (axis == 0 ? 12 : axis == 1 ? 10 : 30) - 2;
    v = std::clamp(v + dir, lo, hi);  // hi itself is just outside the zone: counted out of range
  };
  std::vector<std::vector<Event>> routed;
  std::size_t compared = 0, hazards_compared = 0;
  for (Tick t = 0; t < 45; ++t) {
    std::vector<Event> events;
    for (const Walker& d : drones) events.push_back(Event::of(DroneLocEvent{d.name, d.x, d.y, d.z, 50 * t}, t));
    for (const Walker& b : birds) events.push_back(Event::of(MObsEvent{b.name, b.x, b.y, b.z, 50 * t}, t));
    for (std::size_t s = t * 4; s < std::min<std::size_t>(statics.size(), t * 4 + 4); ++s) {
      events.push_back(Event::of(SObsEvent{statics[s].name, statics[s].x, statics[s].y, statics[s].z}, t));
    }
    std::shuffle(events.begin(), events.end(), rng);  // no stage may depend on the order it is given
    whole.tick(t, events);
    for (auto& r : routed) r.clear();
    plan.route(events, routed);
    for (std::size_t i = 0; i < shards; ++i) parts[i]->tick(t, routed[i]);
    for (std::size_t q = 0; q < 3; ++q) {
      std::vector<MatchKey> expected = whole.matches[q], got;
      for (const auto& p : parts) got.insert(got.end(), p->matches[q].begin(), p->matches[q].end());
      std::sort(expected.begin(), expected.end());
      std::sort(got.begin(), got.end());
      ASSERT_EQ(got, expected) << "listing " << q + 1 << ", tick " << t;
      compared += expected.size();
    }
    const auto all = whole.sinks->current();
    for (const Walker& d : drones) {
      const auto mine = parts[plan.owner_of(d.z)]->sinks->current();
      const auto a = all->for_drone(d.name), b = mine->for_drone(d.name);
      ASSERT_TRUE(std::equal(a.begin(), a.end(), b.begin(), b.end())) << "drone " << d.name << " at z " << d.z << ", tick " << t;
      hazards_compared += a.size();
    }
    for (Walker& d : drones) {
      if (rng() % 3 != 0) step(d);
    }
    for (Walker& b : birds) {
      if (rng() % 5 == 0) step(b);
    }
  }
  EXPECT_GT(compared, 1000u);
  EXPECT_GT(hazards_compared, 100u);
}

TEST(ShardedStage, MatchesAndHazardsAreTheWholeStagesForAnyShardCount) {
  const auto seed = swarmgrid::testing::test_seed();
  SCOPED_TRACE(swarmgrid::testing::seed_note(seed));
  for (const std::size_t shards : {1u, 2u, 3u, 7u}) compare(shards, seed);
}

TEST(ShardedStage, ShardsWatchTheirHaloOnTheWholeZonesBlockGrid) {
  const Zone zone{8, 8, 30, -2, -2, -2};
  const ShardPlan plan(zone, {6, 14}, 2);
  ASSERT_EQ(plan.size(), 3u);
  EXPECT_EQ(plan.shard(0).own_z0, -2);
  EXPECT_EQ(plan.shard(1).own_z0, 6);
  EXPECT_EQ(plan.shard(2).own_z1, 28);
  for (std::size_t i = 0; i < plan.size(); ++i) {
    const Shard& s = plan.shard(i);
    EXPECT_EQ((s.zone.z0 - zone.z0) % 4, 0) << "shard " << i << " off the block grid";
    EXPECT_LE(s.zone.z0, std::max(zone.z0, s.own_z0 - 2)) << "shard " << i;
    EXPECT_GE(s.zone.z0 + s.zone.z, std::min(zone.z0 + zone.z, s.own_z1 + 2)) << "shard " << i;
  }
  EXPECT_EQ(plan.owner_of(-5), 0u);
  EXPECT_EQ(plan.owner_of(6), 1u);
  EXPECT_EQ(plan.owner_of(40), 2u);
  EXPECT_THROW(ShardPlan(zone, {6, 6}, 2), std::invalid_argument);
  EXPECT_THROW(ShardPlan(zone, {40}, 2), std::invalid_argument);
}

}  // namespace
}  // namespace swarmgrid::cep
