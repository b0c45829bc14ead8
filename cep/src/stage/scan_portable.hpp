// The portable scan kernel: a row's hits one entry a step, and the filter of a probe's hits.
#pragma once

#include "stage/probe_args.hpp"
#include "stage/row_run.hpp"

#include <cstddef>
#include <cstdint>

namespace swarmgrid::cep::internal {

// Appends to hits[n..] the seq (low 32 bits) of every entry of the row whose cell is in its block's mask
// and, with kDistinct, whose name is not my_name; returns the new n. No branch on the data: every entry's
// seq is written and the cursor advances by whether it is a hit. The caller leaves room for end - first +
// 64 more. Three forms, chosen at run time by the CPU (StageConfig::scan):
//   - portable: one entry a step;
//   - AVX2: 8 entries a step: each lane picks its 32-bit mask word by block and cell / 32 with a permute and
//     shifts it by cell % 32; the step's hit bits then pick, from a table, the lanes whose seqs to store;
//   - AVX-512 (F, BW, VL, VBMI, VBMI2): 64 entries a step, one byte each: the row's four 64-bit masks are one
//     32-byte table, an entry's bit in it is byte 8 * block + cell / 8, bit cell % 8 (two byte permutes and
//     a byte test give the 64 hit bits, the block being added from the splits as lane masks); the hit
//     lanes are compressed as bytes and their seqs picked by permutes (row_hits_avx512).
// The vector forms read up to 63 entries past the row (IndexColumns::kPad); lanes past it are cleared.
template <bool kDistinct>
[[gnu::always_inline]] inline std::size_t row_hits_portable(const RowRun& r, const std::uint8_t* cell, NameView name,
                                                            const std::uint32_t* seq, NameId my_name, std::uint32_t* hits,
                                                            std::size_t n) noexcept {
  for (std::size_t idx = r.first; idx < r.end; ++idx) {
    const unsigned block = static_cast<unsigned>(idx >= r.split[0]) + static_cast<unsigned>(idx >= r.split[1]) +
                           static_cast<unsigned>(idx >= r.split[2]);
    std::uint64_t take = r.mask[block] >> (cell[idx] & 63u);  // bits 6-7: the tag and a narrow name's bit 16
    if (kDistinct) take &= static_cast<std::uint64_t>(name.at(idx, cell[idx]) != my_name);
    hits[n] = seq[idx];
    n += take & 1u;
  }
  return n;
}

// Keeps, in place and in order, the hits list[0, n) that arrived before me (and, with skip_self, are not
// me); returns how many and the matches they make.
[[gnu::always_inline]] inline Kept filter_portable(const FilterArgs& f, std::uint32_t* list, std::size_t n) noexcept {
  const std::size_t self_on = f.has_self ? 1u : 0u, skip = f.skip_self ? 1u : 0u;
  std::size_t w = 0, selves = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t seq = list[i];
    const std::size_t before = static_cast<std::uint32_t>(seq - f.tail) < f.visible ? 1u : 0u;  // or is me
    const std::size_t itself = (seq == f.mine ? 1u : 0u) & self_on & before;
    const std::size_t keep = before & (1u - (skip & itself));
    list[w] = seq;
    w += keep;
    selves += itself & keep;
  }
  return {w, f.mirrored ? 2 * w - selves : w};
}

}  // namespace swarmgrid::cep::internal
