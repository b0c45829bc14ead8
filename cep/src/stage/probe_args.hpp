// What a scan of one probe is given (ScanArgs), what its filter needs (FilterArgs), and the scan functions'
// types (ScanFn, PairScanFn).
#pragma once

#include "stage/match_buffer.hpp"
#include "stage/query_plan.hpp"
#include "stage/window_index.hpp"
#include "stage/window_store.hpp"

#include <cstddef>
#include <cstdint>
#include <limits>

namespace swarmgrid::cep::internal {

constexpr std::uint64_t kNotInStore = std::numeric_limits<std::uint64_t>::max();  // "no seq": not a copy of me

// The paper's shape over a time window: no residual condition but `A.name != B.name` (or none). Each row
// of blocks is a contiguous run of the index; the rows' hits (their seqs) are written straight into the
// query's match run (row_hits: no branch on the data), then filtered in place in one loop, and the run is
// closed with its header. A branch per entry on whether it is taken would mispredict on this data (at the
// paper's density a probe reads ~128 entries for ~15 hits). Whether a hit arrived before me (seq < horizon:
// only this tick's later arrivals do not) is folded into the cursor's advance, not branched on. Compiled
// once per kernel: with the portable loop inlined, and with the AVX2 and the AVX-512 kernels (the latter
// also filters 16 hits a step).
struct ScanArgs {
  MatchBuffer* batch;
  const Orientation* o;
  const Event* me;  // my copy in my window (what the matches point to)
  NameId my_name;
  std::uint64_t my_seq, horizon;
  const WindowStore* other;
  const RowProbe *probe, *last;  // a paired scan's second probe: unused (the first's rows are its rows)
  const BlockPos* pos;           // the arrival's block and cell
  bool interior;  // every row lies inside the (padded) grid: none is clipped
};

// What the filter of one probe's hits needs. Seqs are compared as offsets from the other window's tail
// in 32-bit arithmetic (IndexColumns: a window spans fewer than 2^31 seqs).
struct FilterArgs {
  std::uint32_t tail;     // the other window's tail, low 32 bits
  std::uint32_t visible;  // horizon - tail: a hit whose seq - tail is below it arrived before me (or is me)
  std::uint32_t mine;     // my own copy's seq in that window, low 32 bits (when has_self)
  bool has_self;          // that window holds my own copy (a self-join)
  bool mirrored;          // each kept seq is two matches, (me, me) one
  bool skip_self;         // drop my own copy (the second orientation of a self-join)
};

struct Kept {
  std::size_t seqs, matches;
};

using ScanFn = void (*)(const ScanArgs&);
using PairScanFn = void (*)(const ScanArgs&, const ScanArgs&);

}  // namespace swarmgrid::cep::internal
