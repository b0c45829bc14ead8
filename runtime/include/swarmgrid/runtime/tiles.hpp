#pragma once
// Tiles (DESIGN.md "Regions"): the zone cut into fixed slabs of z, and the runner that executes one task
// per tile on a oneTBB task arena.
//
// A tile is kTilePlanes consecutive planes of z (the last one may be thinner). Slabs of z because the
// lock table and the World's per-cell arrays are laid out x fastest, z slowest: a tile's cells are one
// contiguous range, so two workers share a cache line only at a tile border. The tiling depends on the
// zone alone, never on the thread count, so whatever is computed per tile and then combined in tile order
// is the same for any number of threads.
//
// TileRunner::run(n, f) calls f(0) .. f(n - 1), one task each, on the arena's workers (they take tiles as
// they free up, so the load evens out), and returns when all have; with one worker it calls them in order
// on the calling thread. The tasks of one run() may run concurrently: f must confine its writes to what
// tile i owns (or to per-tile outputs). Everything written before run() is visible to every task, and
// everything a task wrote is visible after run() returns (the task_group's spawn and wait; stated for
// ThreadSanitizer at the one place the runtime spawns work, tiles.cpp).

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>

namespace swarmgrid::runtime {

struct Tiling {
  static constexpr std::uint32_t kTilePlanes = 8;
  std::uint32_t planes = 1;  // the zone's z
  std::uint32_t count() const noexcept { return (planes + kTilePlanes - 1) / kTilePlanes; }
  // The tile of a cell in plane z (clamped: cells just outside the zone belong to the border tiles).
  std::uint32_t tile_of(std::int32_t z) const noexcept {
    const std::int32_t clamped = z < 0 ? 0 : z >= static_cast<std::int32_t>(planes) ? static_cast<std::int32_t>(planes) - 1 : z;
    return static_cast<std::uint32_t>(clamped) / kTilePlanes;
  }
};

class TileRunner {
 public:
  explicit TileRunner(unsigned threads);
  ~TileRunner();
  TileRunner(const TileRunner&) = delete;
  TileRunner& operator=(const TileRunner&) = delete;

  unsigned threads() const noexcept { return threads_; }
  // f(i) for every i in [0, n), as the file comment says.
  void run(std::size_t n, const std::function<void(std::size_t)>& f);

 private:
  struct Impl;
  unsigned threads_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace swarmgrid::runtime
