#include "swarmgrid/runtime/auditor.hpp"

#include <algorithm>
#include <cstdlib>
#include <unordered_map>

namespace swarmgrid::runtime {

namespace {
std::uint64_t pair_key(std::uint64_t a, std::uint64_t b) { return a << 32 | b; }
}  // namespace

Auditor::Auditor(const Scenario& s, const World& world)
    : world_(world), range_(s.sensing_range), statics_(s.static_obstacles) {}

bool Auditor::within(const Cell& a, const Cell& b) const noexcept {
  return std::abs(a.x - b.x) <= range_ && std::abs(a.y - b.y) <= range_ && std::abs(a.z - b.z) <= range_;
}

std::vector<std::size_t> Auditor::after_birds(const std::vector<Cell>& drones, const std::vector<bool>& flying) {
  std::vector<std::size_t> crashed;
  for (std::size_t d = 0; d < drones.size(); ++d) {
    if (!flying[d]) continue;
    for (const Bird& b : world_.birds()) {
      if (b.position == drones[d]) {
        ++collisions_.moc;  // vertex collision: a bird entered the drone's cell
        crashed.push_back(d);
      }
    }
  }
  std::sort(crashed.begin(), crashed.end());
  crashed.erase(std::unique(crashed.begin(), crashed.end()), crashed.end());
  return crashed;
}

std::vector<std::size_t> Auditor::after_drones(const std::vector<Cell>& before, const std::vector<Cell>& after,
                                               const std::vector<bool>& flying) {
  std::vector<std::size_t> crashed;
  std::unordered_map<lockgrid::CellIndex, std::vector<std::size_t>> by_cell;
  for (std::size_t d = 0; d < after.size(); ++d) {
    if (flying[d]) by_cell[world_.shape().index_of(after[d])].push_back(d);
  }
  for (const auto& [cell, here] : by_cell) {
    if (here.size() > 1) {
      collisions_.u2uc += here.size() * (here.size() - 1) / 2;  // vertex collision, per pair
      crashed.insert(crashed.end(), here.begin(), here.end());
    }
  }
  for (std::size_t a = 0; a < after.size(); ++a) {
    if (!flying[a] || before[a] == after[a]) continue;
    // swap collision: a and b exchanged cells this tick
    auto it = by_cell.find(world_.shape().index_of(before[a]));
    if (it == by_cell.end()) continue;
    for (std::size_t b : it->second) {
      if (b > a && before[b] == after[a]) {
        ++collisions_.u2uc;
        crashed.push_back(a);
        crashed.push_back(b);
      }
    }
  }
  for (std::size_t d = 0; d < after.size(); ++d) {
    if (!flying[d]) continue;
    if (world_.is_static(after[d])) {
      ++collisions_.soc;  // vertex collision with a static obstacle
      crashed.push_back(d);
    }
    for (const Bird& b : world_.birds()) {
      if (b.position == after[d]) {
        ++collisions_.moc;  // vertex collision: the drone entered a bird's cell
        crashed.push_back(d);
      }
    }
  }
  std::sort(crashed.begin(), crashed.end());
  crashed.erase(std::unique(crashed.begin(), crashed.end()), crashed.end());
  return crashed;
}

std::uint64_t Auditor::check_locks(const lockgrid::LockGrid& locks, const std::vector<Cell>& drones,
                                   const std::vector<bool>& flying) {
  std::uint64_t violations = 0;
  const auto& shape = locks.shape();
  std::vector<std::int64_t> expected(shape.cell_count(), -1);
  for (std::size_t d = 0; d < drones.size(); ++d) {
    if (!flying[d]) continue;
    const auto i = shape.index_of(drones[d]);
    expected[i] = static_cast<std::int64_t>(d);
    if (!locks.owner(i).is(static_cast<lockgrid::DroneId>(d))) ++violations;  // a drone not holding its cell
  }
  for (lockgrid::CellIndex i = 0; i < shape.cell_count(); ++i) {
    const lockgrid::Owner o = locks.owner(i);
    if (o.is_drone() && expected[i] != static_cast<std::int64_t>(o.drone_id())) ++violations;  // held by a drone elsewhere
    if (o.is_obstacle() && !world_.is_static(shape.cell_of(i))) ++violations;  // an obstacle marked where there is none
  }
  lock_violations_ += violations;
  return violations;
}

void Auditor::detections(const std::vector<Cell>& drones, const std::vector<bool>& flying) {
  for (std::size_t a = 0; a < drones.size(); ++a) {
    if (!flying[a]) continue;
    for (std::size_t b = a + 1; b < drones.size(); ++b) {
      if (flying[b] && within(drones[a], drones[b])) drone_pairs_.insert(pair_key(a, b));
    }
    for (std::size_t o = 0; o < statics_.size(); ++o) {
      if (within(drones[a], statics_[o])) static_pairs_.insert(pair_key(a, o));
    }
    for (const Bird& b : world_.birds()) {
      if (within(drones[a], b.position)) bird_pairs_.insert(pair_key(a, b.name));
    }
  }
}

}  // namespace swarmgrid::runtime
