#pragma once
// RouteFields: the distance fields (distance_field.hpp) of the destinations drones are flying to, one per
// destination however many drones share it, within a memory budget.
//
// A drone holds a slot for its destination (acquire) and gives it back when it has a new one (release); a
// field whose last drone let go is freed. A destination whose field would exceed the budget gets no slot
// (kNoField, counted in counts().refused): its drones steer by the Manhattan distance, as `proposed`
// does (the budget is what bounds the memory per destination: 4 bytes a cell, a field).
//
// A field is searched when its destination is first acquired, over the map as it is then. PER TICK,
// between the actors' steps, the fields are repaired for the newly known obstacles: prepare(newly_blocked),
// then update_one(i) for every i < size() (the fields are independent: in parallel), then finish().
//
// THREAD SAFETY: acquire, release, prepare and finish on one thread, between steps; update_one(i) for
// distinct i concurrently; field() from any thread while none of those runs.

#include <cstdint>
#include <memory>
#include <span>
#include <unordered_map>
#include <vector>

#include "swarmgrid/agents/distance_field.hpp"

namespace swarmgrid::agents {

class RouteFields {
 public:
  static constexpr std::uint32_t kNoField = 0xFFFFFFFFu;

  RouteFields(const KnownMap& known, std::uint64_t budget_bytes) : known_(known), budget_(budget_bytes) {}

  // The slot of destination's field (searched now if no drone had it), or kNoField past the budget.
  std::uint32_t acquire(lockgrid::CellIndex destination);
  void release(std::uint32_t slot);
  const DistanceField* field(std::uint32_t slot) const noexcept {
    return slot < slots_.size() ? slots_[slot].field.get() : nullptr;
  }

  // The tick's repair, in three calls so that update_one can run in parallel (see above).
  void prepare(std::span<const lockgrid::CellIndex> newly_blocked);
  std::size_t size() const noexcept { return slots_.size(); }
  void update_one(std::size_t slot);
  void finish();

  // Totals since construction: fields searched, cells whose distance a repair changed, obstacles repaired
  // for, destinations refused for the budget.
  struct Counts {
    std::uint64_t built = 0, repaired_cells = 0, obstacles = 0, refused = 0;
  };
  Counts counts() const noexcept { return counts_; }
  std::uint64_t bytes() const noexcept { return bytes_; }

 private:
  struct Slot {
    std::unique_ptr<DistanceField> field;
    std::uint32_t users = 0;
    std::size_t changed = 0;  // update_one's result, summed by finish()
  };
  const KnownMap& known_;
  std::uint64_t budget_;
  std::uint64_t bytes_ = 0;
  std::vector<Slot> slots_;
  std::vector<std::uint32_t> free_slots_;
  std::unordered_map<lockgrid::CellIndex, std::uint32_t> by_destination_;
  std::vector<lockgrid::CellIndex> newly_;
  Counts counts_;
};

}  // namespace swarmgrid::agents
