// DistinctPairs: the distinct (drone, entity) pairs seen at least once (the auditor's detections: U2UD, SOD,
// MOD), as one sorted list of entity ids per drone. A drone's partners are few and come back tick after tick
// (the entities near it), so a lookup is a binary search in one short contiguous list and an insert moves a
// few ids; no node is allocated per pair. Memory: 4 bytes a pair plus a vector header (24 bytes) a drone.
// THREAD SAFETY: after resize(), inserts for different drones may run concurrently (each touches its own
// drone's list only); size() and resize() need quiescence.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace swarmgrid::runtime {

class DistinctPairs {
 public:
  explicit DistinctPairs(std::size_t drones = 0) : partners_(drones) {}
  // Room for drones 0 .. drones - 1 (never shrinks).
  void resize(std::size_t drones) {
    if (drones > partners_.size()) partners_.resize(drones);
  }
  // Records (drone, other), drone < the size given to resize(); true if it was not seen before.
  bool insert(std::size_t drone, std::uint32_t other) {
    std::vector<std::uint32_t>& list = partners_[drone];
    const auto at = std::lower_bound(list.begin(), list.end(), other);
    if (at != list.end() && *at == other) return false;
    list.insert(at, other);
    return true;
  }
  // The pairs recorded: O(drones).
  std::size_t size() const noexcept {
    std::size_t n = 0;
    for (const auto& list : partners_) n += list.size();
    return n;
  }

 private:
  std::vector<std::vector<std::uint32_t>> partners_;  // per drone, its partners' ids in increasing order
};

}  // namespace swarmgrid::runtime
