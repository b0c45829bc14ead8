// The short rows of an interior arrival (rows of at most 2 blocks: the paper's boxes), as the vector kernels
// read them, and where their hits go (OneRun, TwoRuns).
#pragma once

#include "stage/match_buffer.hpp"
#include "stage/probe_args.hpp"
#include "stage/query_plan.hpp"
#include "stage/row_run.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdint>

namespace swarmgrid::cep::internal {

// Up to 16 short rows of an interior arrival from `probe` (its block's entry in the block starts at
// at_block): each row's first entry, its second block's first and its end, read directly (no clipping:
// the arrival is interior); and room made in `hits` once for every entry they hold.
struct ShortRows {
  static constexpr std::size_t kMost = 16;
  std::size_t rows = 0, total = 0;
  std::uint32_t first[kMost], split[kMost], end[kMost];
};
template <class Hits>
[[gnu::always_inline]] inline ShortRows read_short_rows(const RowProbe* probe, const RowProbe* last, const std::uint32_t* at_block,
                                                        Hits& hits) {
  ShortRows out;
  out.rows = std::min<std::size_t>(static_cast<std::size_t>(last - probe), ShortRows::kMost);
  for (std::size_t r = 0; r < out.rows; ++r) {
    const std::uint32_t* const s = at_block + probe[r].delta;
    out.first[r] = s[0];
    out.split[r] = s[1];
    out.end[r] = s[probe[r].len];
    out.total += out.end[r] - out.first[r];
  }
  hits.reserve(out.total);
  return out;
}

// Where a short-row kernel's hits go (OneWindowHits and TwoWindowHits, and their AVX2 forms): the
// index's names and seqs, and the open run of one window's probe (OneRun) or of a paired scan's two
// (TwoRuns, first_is_guest: the first run's window is the guest), with the hits written so far; reserve:
// room for `more` hits in each.
struct OneRun {
  MatchBuffer* batch;
  NameView name;
  const std::uint32_t* seq;
  std::uint32_t* hits;
  std::size_t n;
  void reserve(std::size_t more) { hits = batch->open(n + more); }
};
struct TwoRuns {
  MatchBuffer* batch[2];
  NameView name;
  const std::uint32_t* seq;
  std::uint32_t* hits[2];
  std::size_t n[2];
  bool first_is_guest;
  void reserve(std::size_t more) {
    hits[0] = batch[0]->open(n[0] + more);
    hits[1] = batch[1]->open(n[1] + more);
  }
};

// The runs (OneRun, TwoRuns) of the probe `a` (its run open at list), and of the paired scan of a and b (a's window the host or
// the guest of the shared index both read; neither run holds a hit yet, and neither is opened before the
// first reserve makes room for the rows' entries: an open(0) of each first would cost two more capacity
// tests a scan).
inline OneRun one_run_of(const ScanArgs& a, std::uint32_t* list) {
  const IndexColumns& all = a.other->entries();
  return {a.batch, names_of(all), all.seq(), list, 0};
}
inline TwoRuns two_runs_of(const ScanArgs& a, const ScanArgs& b) {
  const IndexColumns& all = a.other->entries();
  return {{a.batch, b.batch}, names_of(all), all.seq(), {nullptr, nullptr}, {0, 0}, a.other->tag() == 1};
}

}  // namespace swarmgrid::cep::internal
