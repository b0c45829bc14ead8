#pragma once
// Tiles (DESIGN.md "Regions"): the zone cut into fixed slabs of z, and the runner that executes one task
// per tile on a oneTBB task arena.
//
// A tile is `per_tile` consecutive planes of z (the last one may be thinner), as many as a given tile
// count needs; by default one tile for one worker (nothing to share out) and kTilesPerWorker per worker
// otherwise (so that workers taking tiles as they free up even out the load), none thinner than
// kMinTilePlanes planes or smaller than kMinTileCells cells: each tile has its own CEP shard (swarm.hpp),
// whose halo (the queries' reach on both sides, 2 planes for the paper's, and up to 3 more to the block
// grid) is work done twice, and each parallel phase costs a task hand-off per tile. So the paper's zones
// (10^3 and 20^3 cells) are one tile, run on the calling thread whatever the workers. Slabs of z because the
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

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>

namespace swarmgrid::runtime {

struct Tiling {
  static constexpr std::uint32_t kTilesPerWorker = 4;
  static constexpr std::uint32_t kMinTilePlanes = 8;
  static constexpr std::uint64_t kMinTileCells = 1u << 16;
  std::uint32_t planes = 1;    // the zone's z
  std::uint32_t per_tile = 1;  // planes per tile

  // The tiling of a zone of `planes` planes of `plane_cells` cells into `tiles` tiles (0: the default for
  // `workers` workers; more tiles than planes: one plane each).
  static Tiling of(std::uint32_t planes, std::uint64_t plane_cells, std::uint32_t tiles, unsigned workers) noexcept {
    const std::uint32_t z = planes == 0 ? 1 : planes;
    if (tiles != 0) return {z, (z + tiles - 1) / tiles};
    const std::uint32_t n = workers <= 1 ? 1u : kTilesPerWorker * workers;
    const std::uint64_t min_planes = std::max<std::uint64_t>(kMinTilePlanes, (kMinTileCells + plane_cells - 1) / std::max<std::uint64_t>(1, plane_cells));
    return {z, static_cast<std::uint32_t>(std::max<std::uint64_t>(min_planes, (z + n - 1) / n))};
  }
  std::uint32_t count() const noexcept { return (planes + per_tile - 1) / per_tile; }
  // The first plane of tile t (t <= count(): the end, for t == count()).
  std::uint32_t first_plane(std::uint32_t t) const noexcept { return t * per_tile < planes ? t * per_tile : planes; }
  // The tile of a cell in plane z (clamped: cells just outside the zone belong to the border tiles).
  std::uint32_t tile_of(std::int32_t z) const noexcept {
    const std::int32_t clamped = z < 0 ? 0 : z >= static_cast<std::int32_t>(planes) ? static_cast<std::int32_t>(planes) - 1 : z;
    return static_cast<std::uint32_t>(clamped) / per_tile;
  }
};

class TileRunner {
 public:
  explicit TileRunner(unsigned threads);
  ~TileRunner();
  TileRunner(const TileRunner&) = delete;
  TileRunner& operator=(const TileRunner&) = delete;

  unsigned threads() const noexcept { return threads_; }
  // The most tasks ever seen running at once (a count of tasks in flight, kept by every task): what the
  // stress tests assert to know that tiles really ran in parallel.
  unsigned max_concurrency() const noexcept;
  // f(i) for every i in [0, n), as the file comment says.
  void run(std::size_t n, const std::function<void(std::size_t)>& f);

 private:
  struct Impl;
  unsigned threads_;
  std::unique_ptr<Impl> impl_;
};

// f(i) for every i in [0, n): on the runner's workers, or in order on the calling thread without one.
void run_tiles(TileRunner* runner, std::size_t n, const std::function<void(std::size_t)>& f);

}  // namespace swarmgrid::runtime
