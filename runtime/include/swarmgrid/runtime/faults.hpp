#pragma once
// Injected faults (RunConfig::faults, `--fault KIND=RATE[,...]`): what goes wrong between the sensors, the
// approach and the drones, and what the runtime must still guarantee under each (docs/reliability.md).
//
// Every injection is a pure function of (seed, tick, entity, fault), like the rest of deterministic mode:
// fault f strikes entity e at tick t when hash(seed, f, t, e) < rate * 2^64, so a rerun with the same seed
// injects the same faults whatever the threads, and two faults never share a draw.
//
//   kind         entity            what it does, at its rate per entity per tick
//   drop-loc     DroneLocEvent     lost
//   delay-loc    DroneLocEvent     delivered one or two ticks late (before the later tick's own events)
//   dup-loc      DroneLocEvent     delivered twice
//   reorder      any event         delivered one tick late, after the later tick's own events
//   drop-sobs    SObsEvent         lost (a sensed obstacle is re-reported until it is known: World::sense)
//   drop-mobs    MObsEvent         lost
//   noise        DroneLocEvent,    reports a position one cell off along one axis (sensor error about
//                MObsEvent         others: each drone's own cell and locks stay exact)
//   stall        drone             its decided move does not happen this tick
//   fail         drone in flight   dies: stops where it is, reports and senses nothing, and holds its
//                                  cells for the rest of the run
//   slow-worker  tile              the tile's actor task is delayed by the scenario's tick interval
//
// The events' faults are applied by EventFaults, between the World's sensing and the approach; the
// drones' and the tiles' by the tick loop and the approach (tick_loop.cpp, approaches/proposed.cpp).

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "swarmgrid/cep/events.hpp"

namespace swarmgrid::runtime {

enum class Fault : std::uint8_t { drop_loc, delay_loc, dup_loc, reorder, drop_sobs, drop_mobs, noise, stall, fail, slow_worker };
inline constexpr std::size_t kFaultKinds = 10;
std::string_view fault_name(Fault f) noexcept;

struct FaultPlan {
  std::array<double, kFaultKinds> rate{};  // per entity per tick, in [0, 1]; 0: not injected

  double operator[](Fault f) const noexcept { return rate[static_cast<std::size_t>(f)]; }
  bool any() const noexcept;
  // "KIND=RATE[,KIND=RATE...]" (kinds above, each at most once, rates in [0, 1]); "" is no fault. Throws
  // std::invalid_argument naming the item that is not one.
  static FaultPlan parse(std::string_view spec);
  // The plan as parse() reads it, kinds in the table's order ("" for none).
  std::string spec() const;
};

// Whether fault f strikes `entity` at `tick` (see the top).
bool strikes(const FaultPlan& plan, Fault f, std::uint64_t seed, std::uint64_t tick, std::uint64_t entity) noexcept;
// The k-th further draw of the same (f, tick, entity): a delay's length, a noisy report's axis and sign.
std::uint64_t fault_draw(Fault f, std::uint64_t seed, std::uint64_t tick, std::uint64_t entity, std::uint64_t k) noexcept;

// How many times each fault struck, over a run.
struct FaultCounts {
  std::array<std::uint64_t, kFaultKinds> injected{};
  std::uint64_t& operator[](Fault f) noexcept { return injected[static_cast<std::size_t>(f)]; }
  std::uint64_t operator[](Fault f) const noexcept { return injected[static_cast<std::size_t>(f)]; }
  std::uint64_t total() const noexcept;
};

// The network between the sensors and the approach: drop-loc, delay-loc, dup-loc, reorder, drop-sobs,
// drop-mobs and noise, applied to each tick's events. An event's entity is its stream and name.
class EventFaults {
 public:
  EventFaults(const FaultPlan& plan, std::uint64_t seed) : plan_(plan), seed_(seed) {}
  // Replaces `events` (what sensing produced at `tick`) by what the approach receives at `tick`: the
  // delayed events now due, this tick's survivors (a duplicated one twice), then the reordered ones due.
  // A late event keeps the tick it was stamped with (the CEP stage refuses it as late and counts it).
  void deliver(std::uint32_t tick, std::vector<cep::Event>& events);
  const FaultCounts& counts() const noexcept { return counts_; }

 private:
  struct Held {
    std::uint32_t due;
    bool after;  // reorder: after the due tick's own events; delay-loc: before them
    cep::Event event;
  };
  FaultPlan plan_;
  std::uint64_t seed_;
  FaultCounts counts_;
  std::vector<Held> held_;
  std::vector<cep::Event> out_;
};

}  // namespace swarmgrid::runtime
