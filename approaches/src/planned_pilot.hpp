// The offline planners' pilot (PlannedPilot), shared by `pso`, `ga`, `rrt` and `rrtstar` (pso.cpp, ga.cpp,
// sampling.cpp): every drone plans its route at takeoff on the static obstacles, all of them known (a
// generous assumption: the proposed system and PIBT learn them by sensing), knowing nothing of the other
// drones' plans, and flies it one cell per tick, in the same World with the same auditor; no lock table, no
// CEP stage. With replan_on_birds (PSO, its paper's rule) a drone plans again when it detects a moving
// obstacle; the others never replan. A drone that finds no plan stays on the ground (counted in
// `unplanned`; it does not arrive). Deterministic, 1 thread.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <utility>
#include <vector>

#include "swarmgrid/baselines/grid_map.hpp"
#include "swarmgrid/runtime/pilot.hpp"

namespace swarmgrid::approaches::offline {

using baselines::KnownMap;
using baselines::Path;
using runtime::Cell;

// A drone's planner: a path from `from` to `goal` on the map, drawn from the seed (empty: none found).
using Planner = std::function<Path(const KnownMap& map, const Cell& from, const Cell& goal, std::uint64_t seed)>;

inline std::uint64_t drone_seed(std::uint64_t seed, std::size_t drone, std::uint64_t tag) {
  std::uint64_t x = seed * 0x9E3779B97F4A7C15ULL ^ (drone + 1) * 0xBF58476D1CE4E5B9ULL ^ tag;
  x ^= x >> 31;
  return x * 0x94D049BB133111EBULL;
}

// A plan per drone at takeoff, flown one cell per tick; with replan_on_birds, planned again on detecting a
// moving obstacle. tag: the planner's part of every plan's seed (1 pso, 2 ga, 3 rrt, 4 rrtstar: distinct streams).
class PlannedPilot final : public runtime::Pilot {
 public:
  PlannedPilot(Planner planner, std::uint64_t tag, bool replan_on_birds, const runtime::Scenario& s)
      : planner_(std::move(planner)), tag_(tag), replan_on_birds_(replan_on_birds), s_(s), known_(s.shape(), s.static_obstacles),
        plans_(s.starts.size()), at_(s.starts.size(), 0), sensed_birds_(s.starts.size()) {
    for (std::size_t i = 0; i < s.starts.size(); ++i) {
      plans_[i] = plan(i, known_, s.starts[i]);
      if (plans_[i].empty()) ++unplanned_;
    }
  }
  bool takes_off(std::size_t d) override { return !plans_[d].empty(); }
  void sensed(std::uint32_t, const std::vector<cep::Event>& events, const std::vector<Cell>& positions,
              const std::vector<bool>& flying) override {
    if (!replan_on_birds_) return;  // the other baselines fly their plans whatever they sense
    birds_.clear();
    for (const cep::Event& e : events) {
      if (e.type == cep::StreamType::MObsEvent) birds_.push_back({e.name, Cell{e.x, e.y, e.z}});
    }
    for (std::size_t d = 0; d < positions.size(); ++d) {
      if (!flying[d] || positions[d] == s_.destinations[d]) continue;
      // What drone d detects itself: the birds within its sensing range. A new detection (a bird it did
      // not see at the previous tick, or saw in another cell) makes it plan again.
      std::vector<SensedBird>& mine = mine_;
      mine.clear();
      for (const SensedBird& b : birds_) {
        if (std::max({std::abs(b.at.x - positions[d].x), std::abs(b.at.y - positions[d].y),
                      std::abs(b.at.z - positions[d].z)}) <= s_.sensing_range) {
          mine.push_back(b);
        }
      }
      if (mine.empty() || mine == sensed_birds_[d]) {
        sensed_birds_[d].swap(mine);
        continue;
      }
      KnownMap map = known_;
      for (const SensedBird& b : mine) {
        map.block(b.at);
        for (const Cell& step : lockgrid::kFaceSteps) map.block({b.at.x + step.x, b.at.y + step.y, b.at.z + step.z});
      }
      Path fresh;
      if (map.free(positions[d]) && map.free(s_.destinations[d])) fresh = plan(d, map, positions[d]);
      ++replans_;
      if (!fresh.empty()) {  // no better plan found: fly on with the old one
        plans_[d] = std::move(fresh);
        at_[d] = 0;
      }
      sensed_birds_[d].swap(mine);
    }
  }
  void decide(std::uint32_t, std::vector<Cell>& next) override {
    for (std::size_t d = 0; d < next.size(); ++d) {
      if (plans_[d].empty() || at_[d] + 1 >= plans_[d].size()) continue;
      next[d] = plans_[d][++at_[d]];
    }
  }
  void finish(runtime::RunMetrics& m) override {
    m.unplanned = unplanned_;
    m.replans = replans_;
  }

 private:
  struct SensedBird {
    std::uint32_t name;
    Cell at;
    friend bool operator==(const SensedBird&, const SensedBird&) = default;
  };

  Path plan(std::size_t d, const KnownMap& map, const Cell& from) {
    return planner_(map, from, s_.destinations[d], drone_seed(s_.seed, d, tag_ + (replans_ << 8)));
  }

  Planner planner_;
  std::uint64_t tag_;
  bool replan_on_birds_;
  const runtime::Scenario& s_;
  KnownMap known_;
  std::vector<Path> plans_;
  std::vector<std::size_t> at_;  // per drone: its index in its plan
  std::vector<std::vector<SensedBird>> sensed_birds_;
  std::vector<SensedBird> birds_;  // this tick's sensed birds
  std::vector<SensedBird> mine_;   // sensed()'s scratch: the birds one drone detects
  std::uint32_t unplanned_ = 0;
  std::uint64_t replans_ = 0;
};

}  // namespace swarmgrid::approaches::offline
