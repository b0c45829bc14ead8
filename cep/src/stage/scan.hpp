// A probe's scan, for each kernel: its rows' hits, their filter and the run's close (scan_blocks), and the
// paired scan of two windows that share an index. Included by scan_dispatch.cpp only, which instantiates them.
#pragma once

#include "stage/isa.hpp"
#include "stage/probe_args.hpp"
#include "stage/row_run.hpp"
#include "stage/scan_avx2.hpp"
#include "stage/scan_avx512.hpp"
#include "stage/scan_portable.hpp"
#include "stage/short_rows.hpp"

#include <cstddef>
#include <cstdint>

SWARMGRID_CEP_SIMD_WARNINGS_OFF  // to the end of this file (isa.hpp)

namespace swarmgrid::cep::internal {

enum class Kernel : std::uint8_t { portable, avx2, avx512 };

// The end of a probe: its hits list[0, n) filtered (those that arrived before me; the second orientation of
// a self-join drops me) and the run closed.
template <bool kMirrored, Kernel K>
[[gnu::always_inline]] inline void finish_probe(const ScanArgs& a, std::uint32_t* list, std::size_t n) {
  const WindowStore& other = *a.other;
  const FilterArgs f{static_cast<std::uint32_t>(other.tail()),
                     static_cast<std::uint32_t>(a.horizon - other.tail()),
                     static_cast<std::uint32_t>(a.my_seq),
                     a.my_seq != kNotInStore,
                     kMirrored,
                     a.o->skip_self};
  Kept kept;
  if (!kMirrored && a.my_seq == kNotInStore && a.horizon >= other.head()) {
    kept = {n, n};  // every hit arrived before me (a window over a stream processed before mine) and none is me
  } else
#if SWARMGRID_CEP_X86_SIMD
  if constexpr (K == Kernel::avx512) {
    kept = filter_avx512(f, list, n);
  } else if constexpr (K == Kernel::avx2) {
    kept = filter_avx2(f, list, n);
  } else {
    kept = filter_portable(f, list, n);
  }
#else
  kept = filter_portable(f, list, n);
#endif
  a.batch->close(a.me, &other.ring(), a.o->run_flags(), kept.seqs, kept.matches, other.tick_first());
}

// kTagged: the other window shares its index (share_index; the vector kernels only), and only its tag's
// entries count.
template <bool kMirrored, bool kDistinctNames, bool kTagged, Kernel K>
[[gnu::always_inline]] inline void scan_blocks(const ScanArgs& a) {
  static_assert(!kTagged || K != Kernel::portable, "only the vector kernels read a shared index");
  MatchBuffer& batch = *a.batch;
  const WindowStore& other = *a.other;
  const IndexColumns& all = other.entries();
  const std::uint32_t* const seqs = all.seq();
  const NameView names = names_of(all);
  const std::uint8_t* const cells = all.cell();
  const std::uint32_t* const start = other.block_start();
  const NameId my_name = a.my_name;
  const BlockGrid& g = other.grid();
  // First the hits of every row, into the open run (each row's loop is the only one whose exit depends on
  // the data), then one filter for the whole probe.
  std::size_t n = 0;
  std::uint32_t* list = batch.open(0);
  // An interior arrival whose rows are all short (the paper's boxes), on a vector kernel: each row's
  // three offsets read directly, no clipping, and the short form of the kernel.
#if SWARMGRID_CEP_X86_SIMD
  constexpr bool kShortForm = K != Kernel::portable;
#else
  constexpr bool kShortForm = false;
#endif
  if (kShortForm && a.interior && a.o->short_rows) {
#if SWARMGRID_CEP_X86_SIMD
    if constexpr (K == Kernel::avx512) {
      n = short_scan_avx512<kDistinctNames, kTagged>(a, list);
    } else {
      n = short_scan_avx2<kDistinctNames, kTagged>(a, list);
    }
#endif
  } else {
    RowRun run;
    for (const RowProbe* probe = a.probe; probe != a.last; ++probe) {
      if (a.interior) {
        row_run_interior(*probe, a.pos->block, start, run);
      } else if (!row_run(*probe, *a.pos, g, start, run)) {
        continue;  // beyond the zone
      }
      list = batch.open(n + (run.end - run.first));
#if SWARMGRID_CEP_X86_SIMD
      if constexpr (K == Kernel::avx512) {
        n = row_hits_avx512<kDistinctNames, kTagged>(run, cells, names, seqs, my_name, other.tag(), list, n);
      } else if constexpr (K == Kernel::avx2) {
        n = row_hits_avx2<kDistinctNames, kTagged>(run, cells, names, seqs, my_name, other.tag(), list, n);
      } else {
        n = row_hits_portable<kDistinctNames>(run, cells, names, seqs, my_name, list, n);
      }
#else
      n = row_hits_portable<kDistinctNames>(run, cells, names, seqs, my_name, list, n);
#endif
    }
  }
  finish_probe<kMirrored, K>(a, list, n);
}

template <bool kMirrored, bool kDistinctNames>
void scan_blocks_portable(const ScanArgs& a) {
  scan_blocks<kMirrored, kDistinctNames, false, Kernel::portable>(a);
}

#if SWARMGRID_CEP_X86_SIMD
template <bool kMirrored, bool kDistinctNames, bool kTagged>
__attribute__((target(SWARMGRID_AVX2), flatten)) void scan_blocks_avx2(const ScanArgs& a) {
  scan_blocks<kMirrored, kDistinctNames, kTagged, Kernel::avx2>(a);
}

// flatten: the row and filter kernels inlined (always_inline cannot cross scan_blocks, which has no target).
template <bool kMirrored, bool kDistinctNames, bool kTagged>
__attribute__((target(SWARMGRID_AVX512), flatten)) void scan_blocks_avx512(const ScanArgs& a) {
  scan_blocks<kMirrored, kDistinctNames, kTagged, Kernel::avx512>(a);
}

// THE PAIRED SCAN: one arrival's probes of two windows that share an index (share_index: a host, its entries
// tagged 0, and its guest, tagged 1) with the same rows (the same cell offsets: the drone's Listing 1 and
// Listing 3 probes), for an interior arrival whose rows are short, on a vector kernel: each row is read
// once, its hits split by tag into the two probes' runs (each with its own name test), and each probe is
// then filtered and closed as alone. a and b are the two probes' arguments (the same arrival, rows and block;
// a.other and b.other the two windows); the matches are those of the two probes run apart.
template <bool kMirrored1, bool kDistinct1, bool kMirrored2, bool kDistinct2>
__attribute__((target(SWARMGRID_AVX512), flatten)) void scan_pair_avx512(const ScanArgs& a, const ScanArgs& b) {
  const TwoRuns runs = two_runs_of(a, b);
  TwoWindowHits<kDistinct1, kDistinct2> h{runs, my_name_of(a.my_name, runs.name), _mm512_load_si512(kLaneBytes.data())};
  short_rows_avx512(a.probe, a.last, a.other->block_start() + a.pos->block, a.other->entries().cell(), h);
  finish_probe<kMirrored1, Kernel::avx512>(a, h.hits[0], h.n[0]);
  finish_probe<kMirrored2, Kernel::avx512>(b, h.hits[1], h.n[1]);
}

// The paired scan on the AVX2 kernel (TwoWindowHitsAvx2): its rows, then each run filtered and closed.
template <bool kMirrored1, bool kDistinct1, bool kMirrored2, bool kDistinct2, bool kWide, bool kFirstIsGuest>
[[gnu::always_inline]] inline __attribute__((target(SWARMGRID_AVX2))) void pair_rows_avx2(const ScanArgs& a, const ScanArgs& b,
                                                                                       const TwoRuns& runs) {
  TwoWindowHitsAvx2<kDistinct1, kDistinct2, kWide, kFirstIsGuest> h{runs, my_name_avx2(a.my_name, runs.name)};
  short_rows_avx2(a.probe, a.last, a.other->block_start() + a.pos->block, a.other->entries().cell(), h);
  finish_probe<kMirrored1, Kernel::avx2>(a, h.hits[0], h.n[0]);
  finish_probe<kMirrored2, Kernel::avx2>(b, h.hits[1], h.n[1]);
}
template <bool kMirrored1, bool kDistinct1, bool kMirrored2, bool kDistinct2>
__attribute__((target(SWARMGRID_AVX2), flatten)) void scan_pair_avx2(const ScanArgs& a, const ScanArgs& b) {
  const TwoRuns runs = two_runs_of(a, b);
  // The steps specialised for the names' width and which run is the guest's (TwoWindowHitsAvx2), chosen here
  // once instead of tested at every row.
  if (runs.name.wide != nullptr) {
    if (runs.first_is_guest) {
      pair_rows_avx2<kMirrored1, kDistinct1, kMirrored2, kDistinct2, true, true>(a, b, runs);
    } else {
      pair_rows_avx2<kMirrored1, kDistinct1, kMirrored2, kDistinct2, true, false>(a, b, runs);
    }
  } else if (runs.first_is_guest) {
    pair_rows_avx2<kMirrored1, kDistinct1, kMirrored2, kDistinct2, false, true>(a, b, runs);
  } else {
    pair_rows_avx2<kMirrored1, kDistinct1, kMirrored2, kDistinct2, false, false>(a, b, runs);
  }
}
#endif

}  // namespace swarmgrid::cep::internal

SWARMGRID_CEP_SIMD_WARNINGS_ON
