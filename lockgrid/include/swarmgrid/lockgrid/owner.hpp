#pragma once
// What a cell's lock word says about its holder, and the results of the lock table's operations.
// Shared by every implementation of the CellLockTable interface (lock_table.hpp).

#include <concepts>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

#include "swarmgrid/lockgrid/grid_shape.hpp"

namespace swarmgrid::lockgrid {

// Drones are numbered 0 .. kMaxDrones-1 by whoever registers them.
using DroneId = std::uint32_t;

// Layout of the 32-bit owner word of one cell:
//
//   0x00000000              free
//   0x00000001..0xFFFFFFFE  held by drone (word - 1)
//   0xFFFFFFFF              held permanently by a detected static obstacle (the sentinel owner)
//
// One word per cell, no version counter: a cell is only ever written by a CAS from free (acquire, obstacle
// marking) or by its holder (release), so no ABA can make a stale CAS succeed wrongly (a CAS from free
// succeeds only if the cell is free at that instant, whatever happened before).
using OwnerWord = std::uint32_t;
inline constexpr OwnerWord kFreeWord = 0;
inline constexpr OwnerWord kObstacleWord = std::numeric_limits<OwnerWord>::max();
inline constexpr DroneId kMaxDrones = kObstacleWord - 1;  // drone ids 0 .. kMaxDrones-1

constexpr OwnerWord word_of(DroneId d) noexcept { return d + 1; }

class Owner {
 public:
  constexpr Owner() noexcept = default;
  constexpr explicit Owner(OwnerWord w) noexcept : word_(w) {}
  static constexpr Owner free() noexcept { return Owner{kFreeWord}; }
  static constexpr Owner obstacle() noexcept { return Owner{kObstacleWord}; }
  static constexpr Owner drone(DroneId d) noexcept { return Owner{word_of(d)}; }

  constexpr bool is_free() const noexcept { return word_ == kFreeWord; }
  constexpr bool is_obstacle() const noexcept { return word_ == kObstacleWord; }
  constexpr bool is_drone() const noexcept { return !is_free() && !is_obstacle(); }
  // Precondition: is_drone().
  constexpr DroneId drone_id() const noexcept { return word_ - 1; }
  constexpr bool is(DroneId d) const noexcept { return word_ == word_of(d); }
  constexpr OwnerWord word() const noexcept { return word_; }
  friend constexpr bool operator==(Owner, Owner) = default;

 private:
  OwnerWord word_ = kFreeWord;
};

std::string to_string(Owner o);

// Result of try_acquire: either the cell is now the caller's, or it was held and `holder` says by whom
// (at the instant the CAS failed; it may have changed since). Acquiring never waits.
struct AcquireResult {
  bool acquired = false;
  Owner holder;  // the caller itself if acquired (or if it already held the cell: acquired == false then)
  constexpr explicit operator bool() const noexcept { return acquired; }
};

// One worker's count of its successful operations on a lock table (lock_grid.hpp, HELD TALLIES): cells
// drones acquired minus cells they released, cells marked as obstacles. Summed over the workers at
// quiescence: the cells drones hold and the cells marked. Keep each worker's on its own cache line.
struct HeldTally {
  std::int64_t drone_cells = 0;
  std::int64_t obstacle_cells = 0;
  HeldTally& operator+=(const HeldTally& o) noexcept {
    drone_cells += o.drone_cells;
    obstacle_cells += o.obstacle_cells;
    return *this;
  }
};

// Result of release. Releasing a cell the caller does not hold changes nothing and says so.
enum class ReleaseResult : std::uint8_t {
  released,
  not_held_by_caller,
};

// Thrown by callers that treat a protocol violation as a bug (the agents do).
class ProtocolError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

}  // namespace swarmgrid::lockgrid
