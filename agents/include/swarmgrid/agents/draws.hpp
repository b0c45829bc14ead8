#pragma once
// Draws: counter-based random numbers, every one a pure function of what it is about (DESIGN.md
// "Deterministic mode without a global order"): a drone's k-th choice at tick t is mix(seed, t, drone, k),
// never the next value of a stream that other drones, threads or tiles also advance. So a choice does not
// depend on which worker made it or in what order, and a drone carries 8 bytes of random state (its key)
// instead of a generator's (std::mt19937_64: 2.5 KB).
//
// The mixer is SplitMix64's finalizer (Steele, Lea and Flood, "Fast splittable pseudorandom number
// generators", 2014) applied to each word in turn: every output bit depends on every input bit, and
// consecutive counters give uncorrelated values, which is all the navigation's shuffles and coin flips need.

#include <cstdint>

namespace swarmgrid::agents {

// SplitMix64's output function: a bijection of 64-bit words with full avalanche.
constexpr std::uint64_t mix64(std::uint64_t x) noexcept {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// hash(a, b, ...): the words folded one at a time through mix64; order matters.
constexpr std::uint64_t hash_words(std::uint64_t a) noexcept { return mix64(a); }
template <class... Rest>
constexpr std::uint64_t hash_words(std::uint64_t a, std::uint64_t b, Rest... rest) noexcept {
  return hash_words(mix64(a) ^ b, static_cast<std::uint64_t>(rest)...);
}

// The draws of one entity within one tick: the k-th call returns hash(key, tick, k). `key` is the entity's
// own (hash(seed, entity)); a fresh Draws for each (entity, tick) restarts k at 0.
class Draws {
 public:
  constexpr Draws(std::uint64_t key, std::uint64_t tick) noexcept : base_(hash_words(key, tick)) {}
  constexpr std::uint64_t operator()() noexcept { return mix64(base_ ^ mix64(k_++)); }
  // A value in [0, n), n > 0 (the modulo bias of a 64-bit word over n <= 6 is below 10^-18).
  constexpr std::uint64_t below(std::uint64_t n) noexcept { return (*this)() % n; }

 private:
  std::uint64_t base_;
  std::uint64_t k_ = 0;
};

// Heterogeneous speeds: a drone whose key is `key` (hash(seed, drone)) and that moves once every `period`
// ticks may move at `tick` when (tick + key mod period) is a multiple of period: its turns spread by its
// own phase, and a pure function, so that the drone and the tick loop agree on them.
constexpr bool moves_at(std::uint64_t key, std::uint32_t period, std::uint64_t tick) noexcept {
  return period <= 1 || (tick + key % period) % period == 0;
}

}  // namespace swarmgrid::agents
