#pragma once
// The stage's matches as runs (detail::MatchRun) and a position in them (detail::RunCursor): the machinery
// behind MatchView and ArrivedMatches (stage.hpp). Not part of the API: the layout may change.

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "swarmgrid/cep/events.hpp"
#include "swarmgrid/cep/match.hpp"

namespace swarmgrid::cep {

namespace detail {
// How the stage hands matches over (stage/match_buffer.hpp writes them, MatchView reads them): a sequence of runs, each
// one arriving event and the seqs of the events it matched in the other window, instead of a pair of
// pointers per match. A run is this 32-byte header and `count` 32-bit seqs after it (padded to a multiple
// of two, so the next header is 8-byte aligned); the event of seq s is in the other window's chunk
// chunks[(s >> shift) & table_mask], at s's low `shift` bits (stage/event_ring.hpp). An arrival's ~29
// matches at the paper's density cost ~100 bytes so, not 464.
struct MatchRun {
  static constexpr std::uint32_t kFirst = 1;     // me is the match's a (else its b)
  static constexpr std::uint32_t kMirrored = 2;  // per seq, (me, f) then (f, me); (me, me) once (a self-join's both orientations)
  static constexpr std::size_t kBytes = 32;
  const Event* me;          // the arriving event (its copy in its window)
  const Event* const* chunks;  // the other window's chunk table; null for a one-stream match (me alone, count 1, no seq read)
  std::uint32_t count;         // seqs in the run, at least 1
  std::uint32_t flags;
  // The low 32 bits of the first seq the other window gave this tick's arrivals: seq s arrived this tick
  // iff (int32)(s - fresh_from) >= 0 (a window holds fewer than 2^31 events, WindowStore::reserve).
  std::uint32_t fresh_from;
  std::uint16_t table_mask;    // the chunk table's slots - 1 (at most 2^16 - 1)
  std::uint8_t shift;          // log2 of a chunk's events
  std::uint8_t unused = 0;
  static std::size_t bytes(std::uint32_t count) noexcept { return kBytes + 4 * ((static_cast<std::size_t>(count) + 1) & ~std::size_t{1}); }
};
static_assert(sizeof(MatchRun) == MatchRun::kBytes);

// A position in a batch's runs, shared by MatchView's and ArrivedMatches' iterators: the run whose header
// is at `at` (a copy of it in `run`), its i-th seq, and in a mirrored run which orientation (second).
struct RunCursor {
  const unsigned char* at = nullptr;
  const unsigned char* end = nullptr;
  MatchRun run{};
  std::uint32_t i = 0;
  bool second = false;

  // The k-th seq of the run whose header is at `h`, and its event in the run r's ring.
  static std::uint32_t seq_at(const unsigned char* h, std::uint32_t k) noexcept {
    std::uint32_t seq;
    std::memcpy(&seq, h + MatchRun::kBytes + 4 * static_cast<std::size_t>(k), sizeof seq);
    return seq;
  }
  static const Event* event_of(const unsigned char* h, const MatchRun& r, std::uint32_t k) noexcept {
    const std::uint32_t s = seq_at(h, k);
    return r.chunks[(s >> r.shift) & r.table_mask] + (s & ((std::uint32_t{1} << r.shift) - 1));
  }
  const Event* found() const noexcept { return event_of(at, run, i); }
  Match match() const noexcept {
    if (!run.chunks) return {run.me, nullptr};
    const Event* f = found();
    if (run.flags & MatchRun::kMirrored) return second ? Match{f, run.me} : Match{run.me, f};
    return run.flags & MatchRun::kFirst ? Match{run.me, f} : Match{f, run.me};
  }
  // Copies the header at `at` into run (at != end); false if the run reads no other window.
  bool read_header() noexcept {
    std::memcpy(&run, at, sizeof run);
    return run.chunks != nullptr;
  }
  // The next position within the run: the second orientation of a mirrored seq (not of (me, me)), else
  // the next seq. False at the run's end, with i == run.count.
  bool advance() noexcept {
    if ((run.flags & MatchRun::kMirrored) && !second && found() != run.me) {
      second = true;
      return true;
    }
    second = false;
    return ++i < run.count;
  }
  // At the run's end: on to the next run's header (not read).
  void to_next_run() noexcept {
    at += MatchRun::bytes(run.count);
    i = 0;
  }
  bool operator==(const RunCursor& o) const noexcept { return at == o.at && i == o.i && second == o.second; }
};
}  // namespace detail

}  // namespace swarmgrid::cep
