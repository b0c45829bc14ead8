// DistinctPairs: the distinct (drone, entity) pairs seen at least once (the auditor's detections: U2UD, SOD,
// MOD), as one sorted list of entity ids per drone. A drone's partners are few and come back tick after tick
// (the entities near it), so a lookup is a binary search in one short contiguous list and an insert moves a
// few ids; no node is allocated per pair. Memory: 4 bytes a pair plus a vector header (24 bytes) a drone.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace swarmgrid::runtime {

class DistinctPairs {
 public:
  explicit DistinctPairs(std::size_t drones = 0) : partners_(drones) {}
  // Records (drone, other); true if it was not seen before.
  bool insert(std::size_t drone, std::uint32_t other) {
    if (drone >= partners_.size()) partners_.resize(drone + 1);
    std::vector<std::uint32_t>& list = partners_[drone];
    const auto at = std::lower_bound(list.begin(), list.end(), other);
    if (at != list.end() && *at == other) return false;
    list.insert(at, other);
    ++size_;
    return true;
  }
  std::size_t size() const noexcept { return size_; }

 private:
  std::vector<std::vector<std::uint32_t>> partners_;  // per drone, its partners' ids in increasing order
  std::size_t size_ = 0;
};

}  // namespace swarmgrid::runtime
