// The bench's swarm (bench_cep, cep_ticks): the density of the paper's Experiment 4 (100 drones, 50 static
// and 50 moving obstacles in 20x20x20 cells): the zone has 80 cells per drone, there are half as many birds
// and half as many static obstacles as drones. Each tick every drone moves one random step (or hovers) and
// reports its location, every bird reports its location (it moves every 5 ticks), and static obstacles are
// reported once. The same seed gives the same swarm and the same ticks.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "swarmgrid/cep/events.hpp"
#include "swarmgrid/cep/stage.hpp"

namespace swarmgrid::bench {

using cep::DroneLocEvent;
using cep::Event;
using cep::MObsEvent;
using cep::NameId;
using cep::SObsEvent;
using cep::Tick;
using cep::Zone;

// Ticks run before measuring: the paper's 1-second windows (20 ticks of 50 ms) at steady state.
constexpr Tick kWarmTicks = 20;

class Swarm {
 public:
  explicit Swarm(std::int64_t drones, std::uint64_t seed = 7) : rng_(seed) {
    const auto side = static_cast<std::int32_t>(std::lround(std::cbrt(80.0 * static_cast<double>(drones))));
    zone_ = {side, side, side};
    auto random_cell = [&] {
      return std::array<std::int32_t, 3>{static_cast<std::int32_t>(rng_() % static_cast<unsigned>(side)),
                                         static_cast<std::int32_t>(rng_() % static_cast<unsigned>(side)),
                                         static_cast<std::int32_t>(rng_() % static_cast<unsigned>(side))};
    };
    drones_.resize(static_cast<std::size_t>(drones));
    for (auto& d : drones_) d = random_cell();
    birds_.resize(static_cast<std::size_t>(drones / 2));
    for (auto& b : birds_) b = random_cell();
    statics_.resize(static_cast<std::size_t>(drones / 2));
    for (auto& s : statics_) s = random_cell();
  }
  const Zone& zone() const { return zone_; }

  // The events of tick t (drones_only: DroneLocEvents only; limit: at most this many drones report).
  std::vector<Event> tick(Tick t, bool drones_only = false, std::size_t limit = SIZE_MAX) {
    std::vector<Event> out;
    out.reserve(drones_.size() * 2);
    for (std::size_t i = 0; i < drones_.size() && i < limit; ++i) {
      step(drones_[i], 6);
      const auto& p = drones_[i];
      out.push_back(Event::of(DroneLocEvent{static_cast<NameId>(i), p[0], p[1], p[2], 50 * t}, t));
    }
    if (drones_only) return out;
    for (std::size_t i = 0; i < birds_.size(); ++i) {
      if (t % 5 == 0) step(birds_[i], 6);
      const auto& p = birds_[i];
      out.push_back(Event::of(MObsEvent{static_cast<NameId>(i), p[0], p[1], p[2], 50 * t}, t));
    }
    if (t == 0) {
      for (std::size_t i = 0; i < statics_.size(); ++i) {
        const auto& p = statics_[i];
        out.push_back(Event::of(SObsEvent{static_cast<NameId>(i), p[0], p[1], p[2]}, t));
      }
    }
    return out;
  }

 private:
  void step(std::array<std::int32_t, 3>& p, unsigned hover_one_in) {
    const unsigned r = static_cast<unsigned>(rng_() % (hover_one_in + 1));
    if (r >= 6) return;  // hover
    const unsigned axis = r / 2;
    const std::int32_t side = axis == 0 ? zone_.x : axis == 1 ? zone_.y : zone_.z;
    p[axis] = std::clamp(p[axis] + (r % 2 ? 1 : -1), 0, side - 1);
  }
  std::mt19937_64 rng_;
  Zone zone_;
  std::vector<std::array<std::int32_t, 3>> drones_, birds_, statics_;
};

}  // namespace swarmgrid::bench
