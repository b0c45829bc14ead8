// A query compiled for the stage: its orientations, the rows of blocks each probes (RowProbe), and the
// compilation of its where clause into them (compile_query, query_plan.cpp).
#pragma once

#include "stage/cell_cover.hpp"
#include "stage/match_buffer.hpp"
#include "stage/window_index.hpp"
#include "swarmgrid/cep/epl.hpp"
#include "swarmgrid/cep/stage.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace swarmgrid::cep::internal {

// What one orientation probes from an arriving event at one position within its block: a row of up to
// kRowBlocks neighbouring blocks along x (contiguous in the index, so one run of entries), as the block
// offset of its first block, and per block the 64-bit mask of that block's cells the query's offsets reach.
constexpr std::int32_t kRowBlocks = 4;
struct RowProbe {
  std::int32_t dbx, dby, dbz;  // the first block's offset
  std::int32_t len;            // blocks dbx .. dbx + len - 1
  std::int64_t delta;          // dbx + BX * (dby + BY * dbz)
  // Per block of the row, bit k: cell k is at a kept offset from the arrival. Padded with zeros to
  // 2 * kRowBlocks - 1 so that the 4 masks from any block of the row on can be loaded at once.
  std::uint64_t mask[2 * kRowBlocks - 1];
  std::uint8_t upto[kRowBlocks - 1];  // min(m, len) for m = 1..3: where split m - 1 is, unclipped
};

// One way an arriving event takes part in a query: it fills position `arrive` (0 = first stream item,
// 1 = second) and the candidates come from the window of the other position.
struct Orientation {
  int arrive = 0;
  std::size_t other_store = 0;
  bool skip_self = false;  // the second orientation of a self-join: the pair (e, e) was already considered
  // A self-join over one shared window whose offsets and residual are symmetric: both orientations find
  // the same candidates, so one probe emits (e, f) and (f, e), and (e, e) once.
  bool mirrored = false;
  bool short_rows = false;  // spatial: every row spans at most 2 blocks (boxes up to 5 cells along x)
  // Spatial: for each position of the arriving event within its block (0..63), the rows of blocks to
  // read, probes[probe_start[p] .. probe_start[p + 1]).
  std::vector<RowProbe> probes;
  std::uint32_t probe_start[kBlockSide * kBlockSide * kBlockSide + 1] = {};
  // The block offsets every row stays within (per axis): an arrival whose block plus these is inside the
  // zone probes every row whole, without clipping.
  std::int32_t reach_lo[3] = {0, 0, 0}, reach_hi[3] = {0, 0, 0};
  // Spatial: the offsets from a candidate back to the arrivals that find it, and the filter built on them.
  std::vector<std::array<std::int32_t, 3>> back;
  CellCover cover;
  // How its matches' runs read (detail::MatchRun): both orientations per seq, or me as the first or second.
  std::uint32_t run_flags() const noexcept {
    return mirrored ? detail::MatchRun::kMirrored : arrive == 0 ? detail::MatchRun::kFirst : 0u;
  }
};

struct CompiledQuery {
  QueryId id = 0;
  Query query;
  Sink sink;
  QueryPlan plan;
  std::size_t store[2] = {0, 0};
  std::vector<std::int32_t> residual;   // conditions checked per candidate (spatial path)
  bool residual_is_distinct_names = false;
  std::vector<Orientation> by_stream[kStreamTypes];  // orientations an arriving event of each stream takes
  MatchBuffer batch;
  bool delivered = false;  // this tick's first sink call was made
};

// A window's length in ticks (0 for a unique window).
std::int64_t ticks_of(const WindowSpec& w, std::int64_t tick_ms);

// Compiles c's query: its orientations per stream, its plan (c.plan: spatial or general), its residual
// conditions, and for the spatial shape each orientation's probes, reach and cell filter offsets. halo and
// reach_planes grow to the farthest block row (y) and plane (z) any of its probes reads from its arrival's
// block (the rebuild's steps, stage.cpp). The caller makes both windows of a spatial plan spatial.
void compile_query(CompiledQuery& c, const BlockGrid& grid, std::int32_t& halo, std::int32_t& reach_planes);

}  // namespace swarmgrid::cep::internal
