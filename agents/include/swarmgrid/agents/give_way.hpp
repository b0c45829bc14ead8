#pragma once
// GiveWay: priority inheritance drone to drone, decided by the two drones alone (after PIBT, Okumura et
// al., "Priority inheritance with backtracking for iterative multi-agent path finding", AIJ 2022, whose
// central loop over all agents is replaced by a message). A drone whose best next cell is another drone's
// current cell, and whose priority is higher, asks that drone to move first; the asked drone reads its
// mailbox in its own step and, if the request outranks it, flies on with the request's priority, out of
// the way: to any free cell, its own best first; if every cell around it is held by drones, it asks the
// holder of its own best cell in turn (a chain grows by one drone a step). The asker hovers meanwhile and
// takes the cell once it is released, through the lock table as always: the mailbox decides who tries to
// move, never who may enter a cell.
//
// PROTOCOL, per drone: a 64-bit mailbox and a published 32-bit priority (the lock table stays one word a
// cell).
//   publish(d, p)  d's step publishes its priority for askers to compare with: one store.
//   ask(b, p, t, f) the asker at tick t, behind face f of b's cell: a CAS loop on b's mailbox that leaves
//                  there the higher of the request found (if fresh) and (p, t, f). Lock-free: a CAS fails only because another asker
//                  changed the word, and each asker writes it at most once a tick.
//   take(b, t)     b's step at tick t: one exchange with 0; the request read is kept if fresh.
// A request is fresh during the tick it was made and the next (its 16-bit stamp): an asker that stepped
// after the occupant is read in the occupant's next step; older requests are dropped, since the asker has
// asked again or no longer needs the cell. It also says where the asker is (the face of the occupant's
// cell it is behind), so that the occupant, choosing among equally good cells, does not step on along the
// asker's way and have to give way again at the next cell.
// Word: priority << 32 | (tick mod 2^16) << 16 | face << 1 | 1 (zero: empty).
//
// INVARIANTS: (1) between two takes, the mailbox holds the highest request installed since the first (an
// ask installs its request by a CAS from the word it read, and only over a lower or stale one; an ask that
// reads one as high or higher installs nothing, its request covered by that one); (2) nothing here writes
// the lock table, so drone-drone safety is the lock table's alone. models/spin/give_way.pml checks both, with
// the lock protocol beside it, on every interleaving of three drones (models/spin/check.sh).
//
// MEMORY ORDERS: relaxed, all of them. The word is the whole message: the occupant acts on the priority
// and the stamp it reads and on the lock table, whose operations carry their own orderings; nothing written
// before an ask is read because of it. The max of (1) needs only the single modification order of the
// word, which every RMW (the asks' CAS, the take's exchange) reads the latest value of. In deterministic
// mode the schedule orders the asks and takes: every asker of a drone is its face neighbour, so within
// distance 2 of it and of the other askers, and the schedule's tasks order drones within distance 2.
//
// THREAD SAFETY: any thread; a drone's take and publish come from its own step.

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

namespace swarmgrid::agents {

class GiveWay {
 public:
  explicit GiveWay(std::size_t drones)
      : mail_(std::make_unique<std::atomic<std::uint64_t>[]>(drones)),
        priority_(std::make_unique<std::atomic<std::uint32_t>[]>(drones)),
        yielding_(drones) {
    for (std::size_t i = 0; i < drones; ++i) {
      mail_[i].store(0, std::memory_order_relaxed);      // relaxed: before any step; the runtime's hand-off publishes it
      priority_[i].store(0, std::memory_order_relaxed);  // relaxed: as the mailbox above
    }
  }
  std::size_t size() const noexcept { return yielding_.size(); }

  void publish(std::uint32_t d, std::uint32_t priority) noexcept {
    priority_[d].store(priority, std::memory_order_relaxed);  // relaxed: the word is the message (above)
  }
  std::uint32_t priority(std::uint32_t d) const noexcept {
    return priority_[d].load(std::memory_order_relaxed);  // relaxed: as publish
  }
  struct Request {
    std::uint32_t priority = 0;
    std::uint8_t face = 0;  // where the asker is: lockgrid::kFaceSteps[face] from the asked drone's cell
  };
  void ask(std::uint32_t b, std::uint32_t priority, std::uint32_t tick, std::uint8_t face) noexcept {
    const std::uint64_t mine = word(priority, tick, face);
    // Relaxed: the CAS below rereads whatever another asker wrote; only the word's own order matters.
    std::uint64_t seen = mail_[b].load(std::memory_order_relaxed);
    while (!(fresh(seen, tick) && (seen >> 32) >= priority)) {
      // Relaxed on success and failure: the max needs the word's modification order only (above).
      if (mail_[b].compare_exchange_weak(seen, mine, std::memory_order_relaxed, std::memory_order_relaxed)) return;
    }
  }
  // The request waiting for b at tick t, if one is fresh.
  std::optional<Request> take(std::uint32_t b, std::uint32_t tick) noexcept {
    const std::uint64_t w = mail_[b].exchange(0, std::memory_order_relaxed);  // relaxed: as ask
    if (!fresh(w, tick)) return std::nullopt;
    return Request{static_cast<std::uint32_t>(w >> 32), static_cast<std::uint8_t>((w >> 1) & 7u)};
  }

  // The request a drone is giving way to, remembered by the drone itself for kYieldTicks ticks or until it
  // has moved: a chain whose askers pause (a tick's order, a backtrack) does not fall apart before its last
  // drone has made room. Read and written only by drone d's own step (no sharing).
  static constexpr std::uint32_t kYieldTicks = 4;
  struct Yielding {
    Request request;
    std::uint32_t until = 0;  // the last tick it holds
    bool active = false;
  };
  Yielding& yielding(std::uint32_t d) noexcept { return yielding_[d]; }

  static std::uint64_t word(std::uint32_t priority, std::uint32_t tick, std::uint8_t face) noexcept {
    return std::uint64_t{priority} << 32 | std::uint64_t{tick & 0xFFFFu} << 16 | std::uint64_t{face & 7u} << 1 | 1u;
  }
  // Present and stamped t or t - 1 (mod 2^16).
  static bool fresh(std::uint64_t w, std::uint32_t tick) noexcept {
    if (w == 0) return false;
    const std::uint32_t stamp = static_cast<std::uint32_t>(w >> 16) & 0xFFFFu;
    return stamp == (tick & 0xFFFFu) || stamp == ((tick - 1) & 0xFFFFu);
  }

 private:
  std::unique_ptr<std::atomic<std::uint64_t>[]> mail_;
  std::unique_ptr<std::atomic<std::uint32_t>[]> priority_;
  std::vector<Yielding> yielding_;  // one per drone: its size is the drones'
};

}  // namespace swarmgrid::agents
