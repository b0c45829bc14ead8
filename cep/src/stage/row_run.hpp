// One row of a probe as the scan reads it (RowRun), clipped to the zone or interior, and the index's names as
// the kernels read them (NameView).
#pragma once

#include "stage/query_plan.hpp"
#include "stage/window_index.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdint>

namespace swarmgrid::cep::internal {

// One row of a probe as the scan sees it: entries [first, end) of the index, the blocks' boundaries inside
// it (split[m] is where the row's block m + 1 starts; unused ones are `end`, so no entry selects a block
// past the row) and each block's cell mask (mask[0 .. 3] readable; those past the row are never selected).
struct RowRun {
  std::size_t first, end;
  std::uint32_t split[kRowBlocks - 1];
  const std::uint64_t* mask;
};

// The index's names as the kernels read them (IndexColumns): 32-bit (wide), or narrow, each name's low 16
// bits in a 16-bit column and its bit 16 in the cell byte's bit 7.
struct NameView {
  const NameId* wide;        // null when narrow
  const std::uint16_t* low;  // narrow
  NameId at(std::size_t i, std::uint8_t cell) const noexcept {
    return wide ? wide[i] : IndexColumns::whole_name(low[i], cell);
  }
};
inline NameView names_of(const IndexColumns& c) noexcept { return c.narrow() ? NameView{nullptr, c.low()} : NameView{c.name(), nullptr}; }

// The row run of `row` for an arrival at `pos`, clipped to the zone; false if none of it is inside.
inline bool row_run(const RowProbe& row, const BlockPos& pos, const BlockGrid& g, const std::uint32_t* start, RowRun& run) noexcept {
  const std::int32_t* const b = pos.b;
  if (static_cast<std::uint32_t>(b[1] + row.dby) >= static_cast<std::uint32_t>(g.by) ||
      static_cast<std::uint32_t>(b[2] + row.dbz) >= static_cast<std::uint32_t>(g.bz)) {
    return false;
  }
  const std::int32_t x = b[0] + row.dbx;
  const std::int32_t j0 = std::max(0, -x), j1 = std::min(row.len - 1, g.bx - 1 - x);
  if (j0 > j1) return false;
  const auto nb = static_cast<std::uint64_t>(static_cast<std::int64_t>(pos.block) + row.delta + j0);
  const std::int32_t k = j1 - j0 + 1;
  run.first = start[nb];
  run.end = start[nb + static_cast<std::uint64_t>(k)];
  // Without a branch on k (which changes from row to row at the zone's edges): a split past the row is the
  // start of block k, the row's end.
  run.mask = row.mask + j0;
  // min(m, k) arithmetically: g++ compiles std::min here to a branch, which mispredicts.
  static_assert(kRowBlocks == 4);
  const std::uint32_t* const s = start + nb;
  auto upto = [k](std::int32_t m) {
    const std::int32_t d = m - k;
    return static_cast<std::size_t>(k + (d & (d >> 31)));
  };
  run.split[0] = s[upto(1)];
  run.split[1] = s[upto(2)];
  run.split[2] = s[upto(3)];
  return true;
}

// An interior arrival's row: never clipped (the caller checked the orientation's reach).
inline void row_run_interior(const RowProbe& row, std::uint64_t block, const std::uint32_t* start, RowRun& run) noexcept {
  const std::uint32_t* const s = start + static_cast<std::uint64_t>(static_cast<std::int64_t>(block) + row.delta);
  run.first = s[0];
  run.end = s[row.len];
  run.mask = row.mask;
  run.split[0] = s[row.upto[0]];
  run.split[1] = s[row.upto[1]];
  run.split[2] = s[row.upto[2]];
}

}  // namespace swarmgrid::cep::internal
