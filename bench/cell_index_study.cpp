// cell_index_study: a design study, not a part of the stage. Would a window index sorted by CELL probe faster
// than the stage's index, sorted by block and seq, whose probe tests every entry of 4 rows of 2 blocks
// against its block's mask? With cells sorted, a probe of the paper's cross shape (|dx|, |dy|, |dz| <= 2,
// one of them 0) is a list of SEGMENTS of cells, each a contiguous run of entries that are all geometric
// hits: no entry is tested for its cell, and a probe reads the ~36 entries of its 61 cells instead of the
// ~190 of 8 blocks. Two layouts (--layout):
//   blocks  the stage's 4x4x4 blocks, each block's entries by cell, 64 counts a block: 34 segments a probe
//           (session 15);
//   rows    the zone's cells x fastest over the whole zone, cut into chunks of 64 x-adjacent cells, 64
//           counts a chunk: 25 segments a probe, a line of 5 cells along x one segment whichever chunks it
//           crosses (session 17). Variants: rows32 (one 32-bit count a cell, no chunk starts), rows-pairs
//           (an entry's seq and key in one 8-byte word, one line read a segment instead of two),
//           rows-blockorder (the arrivals in the stage's block order instead of the rows' own); --band N
//           takes the arrivals in bands of N rows (y), plane by plane within a band.
//
// The study builds that index for the bench's swarm (bench_swarm.hpp) at tick 20 (the drone and bird windows
// of the paper's Listings 1 and 3, as the stage's shared index holds them: both windows in one index, each
// entry tagged), then runs every arrival of tick 20 in the processing order: a drone's paired probe (its
// drone hits, not itself and before its horizon, and its bird hits, as two runs of seqs) and a bird's probe
// (the drones of earlier ticks). Then, in the same run, the stage itself runs the same ticks: its matches
// of tick 20 must be the study's hits (the study's check: the stage is the one tested against the
// reference evaluator), and it reports its match time of tick 20 per arrival: that also holds the Listing 2
// probes, the per-arrival dispatch, the runs' headers and the sinks' batches, which the study's probes do
// not, so the study's figure is a lower bound for the layout and the comparison favours it. What the layout
// would also cost, the merge that keeps the cells sorted as entries expire and arrive, is not modelled: it
// can only add.
//
//   build/release/bench/cell_index_study --drones 100000 --reps 20 [--layout rows --band 32]
//   valgrind --tool=callgrind --toggle-collect='*measured_probes*' build/release/bench/cell_index_study --drones 100000 --reps 1 --stage-reps 0
//
// Findings on the machines measured: docs/cep-speed.md ("Session 15", "Session 17").
#include <CLI/CLI.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <tuple>
#include <vector>

#include "bench_swarm.hpp"
#include "swarmgrid/cep/stage.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define STUDY_AVX2 __attribute__((target("avx2,bmi,bmi2,popcnt")))

namespace {

using namespace swarmgrid;
using cep::Event;
using cep::StreamType;

// The stage's blocks: 4 x 4 x 4 cells, x fastest, one layer of empty blocks around the zone.
struct Grid {
  std::int64_t bx, by, bz;
  std::int64_t blocks() const { return bx * by * bz; }
  std::int64_t block_of(const Event& e) const { return (e.x / 4 + 1) + bx * ((e.y / 4 + 1) + by * (e.z / 4 + 1)); }
  static int cell_of(const Event& e) { return (e.x & 3) | (e.y & 3) << 2 | (e.z & 3) << 4; }
};

constexpr std::uint32_t kBirdTag = 0x80000000u;  // a key's tag bit: the entry is the birds' window's

struct Entry {
  std::uint32_t seq;  // in its window
  std::uint32_t key;  // name | tag
  std::int64_t flat;  // its cell's place in the layout: block * 64 + cell (blocks), or the cell's number (rows)
};

// The index: entries sorted by flat index (block or chunk of 64 cells, then cell), stably (so by seq within a
// cell and window); start[b] block b's first entry; cum[b * 64 + c] its entries in cells below c. Entries are
// 8 bytes (seq and key columns), blocks 68 (start and counts), against the stage's 7 and 4.
struct Index {
  std::vector<std::uint32_t> start;
  std::vector<std::uint8_t> cum;
  std::vector<std::uint32_t> seq, key;  // 8 readable past the end (a segment's copy is 8 wide)
  std::vector<std::uint32_t> prefix;    // --layout rows32: the entries before each cell, 32 bits a cell
  std::vector<std::uint64_t> pair;      // --layout rows-pairs: seq and key of an entry in one 8-byte word
};

// blocks: the blocks (or chunks) of 64 cells; with_prefix, with_pairs: also the columns of --layout rows32
// and rows-pairs.
Index build(std::int64_t blocks, std::vector<Entry> es, bool with_prefix, bool with_pairs) {
  std::stable_sort(es.begin(), es.end(), [](const Entry& a, const Entry& b) { return a.flat < b.flat; });
  Index ix;
  ix.start.assign(static_cast<std::size_t>(blocks) + 1, 0);
  ix.cum.assign(static_cast<std::size_t>(blocks) * 64 + 64, 0);  // the sentinel block's counts: 0
  std::vector<std::uint32_t> count(static_cast<std::size_t>(blocks) * 64, 0);
  for (const Entry& e : es) ++count[static_cast<std::size_t>(e.flat)];
  std::uint32_t at = 0;
  for (std::int64_t b = 0; b < blocks; ++b) {
    ix.start[static_cast<std::size_t>(b)] = at;
    std::uint32_t in = 0;
    for (int c = 0; c < 64; ++c) {
      const auto i = static_cast<std::size_t>(b * 64 + c);
      ix.cum[i] = static_cast<std::uint8_t>(in);
      in += count[i];
    }
    if (in > 255) {
      std::fprintf(stderr, "cell_index_study: a block or chunk holds %u entries, more than its 8-bit counts can (use fewer drones)\n", in);
      std::exit(1);
    }
    at += in;
  }
  ix.start[static_cast<std::size_t>(blocks)] = at;
  if (with_prefix) {
    ix.prefix.resize(static_cast<std::size_t>(blocks) * 64 + 1);
    for (std::size_t i = 0; i + 1 < ix.prefix.size(); ++i) ix.prefix[i] = ix.start[i >> 6] + ix.cum[i];
    ix.prefix.back() = at;
  }
  if (with_pairs) {
    ix.pair.resize(es.size() + 8);
    for (std::size_t i = 0; i < es.size(); ++i) ix.pair[i] = es[i].seq | std::uint64_t{es[i].key} << 32;
  }
  ix.seq.resize(es.size() + 8);
  ix.key.resize(es.size() + 8);
  for (std::size_t i = 0; i < es.size(); ++i) {
    ix.seq[i] = es[i].seq;
    ix.key[i] = es[i].key;
  }
  return ix;
}

// A segment: the cells [d0, d1), flat index deltas from the arrival's base (Arrival::base). The entries of a
// segment are [start[i >> 6] + cum[i]) for i = base + d0 .. base + d1 (cell 64 of a block or chunk is the
// next one's cell 0).
struct Segment {
  std::int32_t d0, d1;
};

// The cross shape's segments for each of the 64 positions in a block: 9 lines of 5 cells along x (dy or dz
// 0), each across 2 blocks, and 16 single cells: 34.
std::vector<std::vector<Segment>> cross_segments(const Grid& g) {
  std::vector<std::vector<Segment>> out(64);
  for (int p = 0; p < 64; ++p) {
    const int px = p & 3, py = (p >> 2) & 3, pz = p >> 4;
    for (int dz = -2; dz <= 2; ++dz) {
      for (int dy = -2; dy <= 2; ++dy) {
        const int reach = (dy == 0 || dz == 0) ? 2 : 0;
        const int y = py + dy + 4, z = pz + dz + 4;  // +4: one block down, so that / and & are floor and mod
        for (int x = px - reach + 4; x <= px + reach + 4;) {
          const int last = std::min(px + reach + 4, (x / 4) * 4 + 3);
          const std::int64_t block = (x / 4 - 1) + g.bx * ((y / 4 - 1) + g.by * (z / 4 - 1));
          const int c0 = (x & 3) | (y & 3) << 2 | (z & 3) << 4;
          out[static_cast<std::size_t>(p)].push_back(
              {static_cast<std::int32_t>(block * 64 + c0), static_cast<std::int32_t>(block * 64 + c0 + (last - x + 1))});
          x = last + 1;
        }
      }
    }
  }
  return out;
}

// THE ROWS LAYOUT (--layout rows): the zone's cells numbered x fastest over the whole zone, flat = x' + w *
// (y' + r * z') with x' = x + 2, y' = y + 2, z' = z + 2 (two empty cells around the zone on every side, so
// that no segment leaves the array) and w a multiple of 64, cut into chunks of 64 cells (x-adjacent cells
// of one row), each chunk with its start and 64 counts, as a block is above. A chunk's cell 64 is the next
// chunk's cell 0, so a run of x-adjacent cells is one segment whichever chunks it crosses: the cross shape
// is 25 segments, the same for every arrival (9 lines of 5 cells along x where dy or dz is 0, and 16 single
// cells), where 4x4x4 blocks cut each line in two (34).
struct RowGrid {
  std::int64_t w, r, p;  // row width (a multiple of 64), rows a plane, planes
  std::int64_t chunks() const { return w * r * p / 64; }
  std::int64_t flat_of(const Event& e) const { return (e.x + 2) + w * ((e.y + 2) + r * (e.z + 2)); }
};

std::vector<std::vector<Segment>> row_segments(const RowGrid& g) {
  std::vector<Segment> one;
  for (int dz = -2; dz <= 2; ++dz) {
    for (int dy = -2; dy <= 2; ++dy) {
      const int reach = (dy == 0 || dz == 0) ? 2 : 0;
      const std::int64_t d = g.w * (dy + g.r * dz);
      one.push_back({static_cast<std::int32_t>(d - reach), static_cast<std::int32_t>(d + reach + 1)});
    }
  }
  return {one};
}

// kPositions[m]: the positions of m's set bits, one per byte from the lowest (the lanes a compress keeps).
const std::array<std::uint64_t, 256> kPositions = [] {
  std::array<std::uint64_t, 256> t{};
  for (unsigned m = 0; m < 256; ++m) {
    unsigned k = 0;
    for (unsigned i = 0; i < 8; ++i) {
      if (m >> i & 1) t[m] |= std::uint64_t{i} << (8 * k++);
    }
  }
  return t;
}();

STUDY_AVX2 inline __m256i kept_lanes(unsigned m) {
  return _mm256_cvtepu8_epi32(_mm_cvtsi64_si128(static_cast<long long>(kPositions[m])));
}

// How a probe reads the index: chunk starts and 8-bit counts, and the seq and key columns (blocks, rows);
// one 32-bit count a cell (rows32); seq and key in one 8-byte word (rows-pairs).
enum class Reads { counts, prefix, pairs };

// The candidates of a probe: every entry of its segments, seqs and keys, 8 copied a step (a segment of more
// than 8 entries takes more steps). Returns their number.
template <Reads kReads>
STUDY_AVX2 inline std::size_t gather(const Index& ix, const std::vector<Segment>& segments, std::int64_t base, std::uint32_t* seqs,
                                     std::uint32_t* keys) {
  // The columns' addresses held in locals: the vector stores may alias anything, the vectors' members too.
  const std::uint32_t* const start = ix.start.data();
  const std::uint8_t* const cum = ix.cum.data();
  const std::uint32_t* const prefix = ix.prefix.data();
  const std::uint32_t* const seq = ix.seq.data();
  const std::uint32_t* const key = ix.key.data();
  const Segment* const end = segments.data() + segments.size();
  const std::uint64_t* const pair = ix.pair.data();
  auto copy8 = [&](std::size_t to, std::uint32_t from) STUDY_AVX2 {
    if constexpr (kReads == Reads::pairs) {
      // two loads of 4 (seq, key) words, each split into its seqs (low half) and keys (high half)
      const __m256i split = _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7);
      const __m256i a = _mm256_permutevar8x32_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(pair + from)), split);
      const __m256i b = _mm256_permutevar8x32_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(pair + from + 4)), split);
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(seqs + to), _mm256_permute2x128_si256(a, b, 0x20));
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(keys + to), _mm256_permute2x128_si256(a, b, 0x31));
      return;
    }
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(seqs + to), _mm256_loadu_si256(reinterpret_cast<const __m256i*>(seq + from)));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(keys + to), _mm256_loadu_si256(reinterpret_cast<const __m256i*>(key + from)));
  };
  std::size_t n = 0;
  for (const Segment* s = segments.data(); s != end; ++s) {
    const std::int64_t i0 = base + s->d0, i1 = base + s->d1;
    std::uint32_t lo, hi;
    if constexpr (kReads == Reads::prefix) {
      lo = prefix[i0];
      hi = prefix[i1];
    } else {
      lo = start[i0 >> 6] + cum[i0];
      hi = start[i1 >> 6] + cum[i1];
    }
    copy8(n, lo);  // one step holds a segment of up to 8 entries: almost all of them at the paper's density
    if (__builtin_expect(hi - lo > 8, 0)) {
      for (std::uint32_t k = 8; k < hi - lo; k += 8) copy8(n + k, lo + k);
    }
    n += hi - lo;
  }
  return n;
}

// The unsigned x < h of each lane, h given biased by 2^31 (AVX2 compares signed).
STUDY_AVX2 inline __m256i below(__m256i x, __m256i h_biased) {
  return _mm256_cmpgt_epi32(h_biased, _mm256_xor_si256(x, _mm256_set1_epi32(INT32_MIN)));
}

// A drone's candidates split into its two runs: drones (not itself, seq below its horizon) and birds (all).
STUDY_AVX2 void split_drone(const std::uint32_t* seqs, const std::uint32_t* keys, std::size_t n, std::uint32_t me, std::uint32_t horizon,
                            std::uint32_t* drones, std::size_t& nd, std::uint32_t* birds, std::size_t& nb) {
  const __m256i my_key = _mm256_set1_epi32(static_cast<int>(me));
  const __m256i h = _mm256_set1_epi32(static_cast<int>(horizon ^ 0x80000000u));
  nd = nb = 0;
  for (std::size_t i = 0; i < n; i += 8) {
    const unsigned valid = n - i >= 8 ? 0xffu : (1u << (n - i)) - 1;
    const __m256i s = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(seqs + i));
    const __m256i k = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(keys + i));
    const unsigned bird = static_cast<unsigned>(_mm256_movemask_ps(_mm256_castsi256_ps(k))) & valid;
    const __m256i ok = _mm256_andnot_si256(_mm256_cmpeq_epi32(k, my_key), below(s, h));
    const unsigned drone = static_cast<unsigned>(_mm256_movemask_ps(_mm256_castsi256_ps(ok))) & valid & ~bird;
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(drones + nd), _mm256_permutevar8x32_epi32(s, kept_lanes(drone)));
    nd += static_cast<unsigned>(__builtin_popcount(drone));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(birds + nb), _mm256_permutevar8x32_epi32(s, kept_lanes(bird)));
    nb += static_cast<unsigned>(__builtin_popcount(bird));
  }
}

// A bird's candidates: the drones (untagged) below its horizon.
STUDY_AVX2 std::size_t split_bird(const std::uint32_t* seqs, const std::uint32_t* keys, std::size_t n, std::uint32_t horizon,
                                  std::uint32_t* drones) {
  const __m256i h = _mm256_set1_epi32(static_cast<int>(horizon ^ 0x80000000u));
  std::size_t nd = 0;
  for (std::size_t i = 0; i < n; i += 8) {
    const unsigned valid = n - i >= 8 ? 0xffu : (1u << (n - i)) - 1;
    const __m256i s = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(seqs + i));
    const __m256i k = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(keys + i));
    const unsigned m = static_cast<unsigned>(_mm256_movemask_ps(_mm256_castsi256_ps(_mm256_andnot_si256(k, below(s, h))))) & valid;
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(drones + nd), _mm256_permutevar8x32_epi32(s, kept_lanes(m)));
    nd += static_cast<unsigned>(__builtin_popcount(m));
  }
  return nd;
}

struct Arrival {
  std::int64_t base;  // the flat index the segments' deltas are from: the block * 64 (blocks), the cell's (rows)
  int list;           // which segment list: the cell in its block (blocks), 0 (rows)
  bool bird;
  std::uint32_t name, horizon;  // horizon: a drone sees the drones before it (and itself), a bird those of earlier ticks
};

// A tick's hits: a drone's of drones (Listing 1: each is 2 matches, both orientations) and of birds (Listing
// 3), a bird's of drones (Listing 3, the bird's orientation).
struct Hits {
  std::uint64_t drone_drone = 0, drone_bird = 0, bird_drone = 0;
  std::uint64_t total() const { return drone_drone + drone_bird + bird_drone; }
};

// Every arrival's probe, in order; the runs written to `out` as a ring of room (as the stage's sink batches
// keep its buffer small). Not inlined, for callgrind's --toggle-collect.
template <Reads kReads>
[[gnu::noinline]] Hits measured_probes(const Index& ix, const std::vector<std::vector<Segment>>& segments,
                                                const std::vector<Arrival>& arrivals, std::vector<std::uint32_t>& out,
                                                std::vector<std::uint32_t>& seqs, std::vector<std::uint32_t>& keys) {
  Hits hits;
  std::size_t used = 0;
  for (const Arrival& a : arrivals) {
    if (used + 2 * seqs.size() + 16 > out.size()) used = 0;
    const std::size_t n = gather<kReads>(ix, segments[static_cast<std::size_t>(a.list)], a.base, seqs.data(), keys.data());
    if (a.bird) {
      const std::size_t k = split_bird(seqs.data(), keys.data(), n, a.horizon, out.data() + used);
      used += k + 8;
      hits.bird_drone += k;
    } else {
      std::size_t nd = 0, nb = 0;
      split_drone(seqs.data(), keys.data(), n, a.name, a.horizon, out.data() + used, nd, out.data() + used + n + 8, nb);
      used += n + nb + 16;
      hits.drone_drone += nd;
      hits.drone_bird += nb;
    }
  }
  return hits;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cell_index_study: a cell-sorted block index's probes against the stage's (a design study, docs/cep-speed.md)"};
  std::int64_t drones = 100000;
  int reps = 20, stage_reps = 5;
  std::string layout = "blocks";
  int band = 0;
  app.add_option("--drones", drones, "live drones")->check(CLI::Range(std::int64_t{100}, std::int64_t{1000000}))->capture_default_str();
  app.add_option("--reps", reps, "timed passes over the tick's probes (the best is reported)")->check(CLI::Range(1, 1000))->capture_default_str();
  app.add_option("--stage-reps", stage_reps, "stages run to tick 20 for the comparison (the best is reported; 0: none)")
      ->check(CLI::Range(0, 100))
      ->capture_default_str();
  app.add_option("--layout", layout, "blocks: 4x4x4 blocks, 34 segments a probe; rows: x-contiguous rows in chunks of 64 cells, 25")
      ->check(CLI::IsMember({"blocks", "rows", "rows32", "rows-blockorder", "rows-pairs"}))
      ->capture_default_str();
  app.add_option("--band", band, "rows: the arrivals in bands of this many rows (y), each band plane by plane (0: one band)")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  const bool rows = layout != "blocks";
  const bool block_order = layout == "rows-blockorder";
  if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("bmi2")) {
    std::fprintf(stderr, "cell_index_study: this CPU has no AVX2 and BMI2, which the study's probes use\n");
    return 2;
  }
  constexpr cep::Tick kTick = bench::kWarmTicks;  // the measured tick: its windows hold ticks 1 .. 20
  bench::Swarm swarm(drones);
  std::vector<std::vector<Event>> ticks;
  for (cep::Tick t = 0; t <= kTick; ++t) ticks.push_back(swarm.tick(t));
  const cep::Zone zone = swarm.zone();
  const Grid g{(zone.x + 3) / 4 + 2, (zone.y + 3) / 4 + 2, (zone.z + 3) / 4 + 2};
  const RowGrid rg{(zone.x + 4 + 63) / 64 * 64, zone.y + 4, zone.z + 4};
  // An event's flat index in the chosen layout (its block's or chunk's first cell's, plus its cell's place there).
  auto flat_of = [&](const Event& e) { return rows ? rg.flat_of(e) : g.block_of(e) * 64 + Grid::cell_of(e); };

  // The windows' entries, each tick's in a processing order: blocks, the stage's in one band (block, birds
  // before drones, cell, name: stage.hpp), as the stage orders zones of up to 10^5 drones' (band_rows_of);
  // rows, by flat index (plane, row, x), then birds before drones, then name. A tick's matches do not depend
  // on the order (each same-tick drone pair is found once, by the later of the two, and counted twice).
  std::vector<Entry> entries;
  std::vector<Arrival> arrivals;
  std::uint32_t drone_seq = 0, bird_seq = 0;
  for (cep::Tick t = kTick - 19; t <= kTick; ++t) {
    std::vector<Event> order;
    for (const Event& e : ticks[static_cast<std::size_t>(t)]) {
      if (e.type != StreamType::SObsEvent) order.push_back(e);
    }
    auto key = [&](const Event& e) {
      // bands of `band` rows (y): band by band, each plane by plane, row by row, x fastest
      const std::int64_t banded = band > 0 ? (e.y + 2) / band * (rg.w * rg.r * rg.p) + flat_of(e) : flat_of(e);
      return rows && !block_order ? std::tuple{banded, e.type == StreamType::DroneLocEvent, 0, e.name}
                  : std::tuple{g.block_of(e), e.type == StreamType::DroneLocEvent, Grid::cell_of(e), e.name};
    };
    std::sort(order.begin(), order.end(), [&](const Event& a, const Event& b) { return key(a) < key(b); });
    const std::uint32_t tick_first = drone_seq;
    for (const Event& e : order) {
      const bool bird = e.type == StreamType::MObsEvent;
      const std::uint32_t seq = bird ? bird_seq++ : drone_seq++;
      entries.push_back({seq, e.name | (bird ? kBirdTag : 0u), flat_of(e)});
      if (t == kTick) {
        arrivals.push_back({rows ? flat_of(e) : g.block_of(e) * 64, rows ? 0 : Grid::cell_of(e), bird, e.name, bird ? tick_first : seq + 1});
      }
    }
  }
  const Index ix = build(rows ? rg.chunks() : g.blocks(), entries, layout == "rows32", layout == "rows-pairs");
  const auto segments = rows ? row_segments(rg) : cross_segments(g);
  // Room for a probe's candidates: its segments' entries, each segment within 2 blocks or chunks.
  std::size_t most = 0;
  for (std::size_t b = 0; b + 1 < ix.start.size(); ++b) most = std::max<std::size_t>(most, ix.start[b + 1] - ix.start[b]);
  const std::size_t room = 2 * segments[0].size() * most + 64;
  std::vector<std::uint32_t> seqs(room), keys(room), out(std::size_t{1} << 20);
  std::printf("cell_index_study: %lld drones, zone %d^3, %zu entries in %lld %s, %zu arrivals, %zu segments a probe\n",
              static_cast<long long>(drones), zone.x, entries.size(), static_cast<long long>(ix.start.size() - 1),
              rows ? "chunks of 64 x-adjacent cells" : "4x4x4 blocks", arrivals.size(), segments[0].size());
  Hits hits;
  double best = 1e300;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    hits = layout == "rows32"       ? measured_probes<Reads::prefix>(ix, segments, arrivals, out, seqs, keys)
           : layout == "rows-pairs" ? measured_probes<Reads::pairs>(ix, segments, arrivals, out, seqs, keys)
                                    : measured_probes<Reads::counts>(ix, segments, arrivals, out, seqs, keys);
    best = std::min(best, std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count());
  }
  std::printf("cell-sorted index (%s), the probes alone: %.1f ns an arrival (best of %d), %.2f hits an arrival\n", layout.c_str(), best / static_cast<double>(arrivals.size()),
              reps, static_cast<double>(hits.total()) / static_cast<double>(arrivals.size()));

  // The stage on the same ticks: its match time at tick 20 (phase_times().match_ns), per arrival of tick 20.
  // Its matches of Listings 1 and 3 at tick 20 are the study's hits (Listing 1's twice), which checks that
  // the study probes what the stage does.
  double stage_best = 1e300;
  std::string kernel;
  std::uint64_t matches[4] = {0, 0, 0, 0};  // by listing, at tick 20
  for (int r = 0; r < stage_reps; ++r) {
    cep::StageConfig config{zone, 50, 1u << 23};
    cep::CepStage stage(config);
    kernel = cep::to_string(stage.scan_kernel());
    for (int listing = 1; listing <= 3; ++listing) {
      stage.add_query(cep::parse_epl(cep::paper_query_text(listing)), [&matches, listing](const cep::MatchBatch& b) {
        if (b.tick() == kTick) matches[listing] += b.size();
      });
    }
    for (cep::Tick t = 0; t < kTick; ++t) stage.process_tick(t, ticks[static_cast<std::size_t>(t)]);
    const double before = stage.phase_times().match_ns;
    std::fill(std::begin(matches), std::end(matches), 0);
    stage.process_tick(kTick, ticks[static_cast<std::size_t>(kTick)]);
    stage_best = std::min(stage_best, stage.phase_times().match_ns - before);
  }
  if (stage_reps > 0) {
    if (matches[1] != 2 * hits.drone_drone || matches[3] != hits.drone_bird + hits.bird_drone) {
      std::fprintf(stderr, "cell_index_study: the stage's matches at tick 20 (Listing 1 %llu, Listing 3 %llu) are not the study's (%llu, %llu)\n",
                   static_cast<unsigned long long>(matches[1]), static_cast<unsigned long long>(matches[3]),
                   static_cast<unsigned long long>(2 * hits.drone_drone), static_cast<unsigned long long>(hits.drone_bird + hits.bird_drone));
      return 1;
    }
    std::printf("the stage's matches at tick 20: Listing 1 %llu, Listing 3 %llu, the study's\n", static_cast<unsigned long long>(matches[1]),
                static_cast<unsigned long long>(matches[3]));
    std::printf("the stage (%s scan), matching the same tick (Listings 1-3, runs, sinks): %.1f ns an arrival (best of %d)\n",
                kernel.c_str(),
                stage_best / static_cast<double>(arrivals.size()), stage_reps);
  }
  return 0;
}

#else
int main() {
  std::fprintf(stderr, "cell_index_study: x86-64 with GCC or Clang only (AVX2 intrinsics)\n");
  return 2;
}
#endif
