#include "swarmgrid/baselines/greedy_ga.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace swarmgrid::baselines {

namespace {

using Genes = std::vector<std::uint8_t>;

Cell add(const Cell& c, const Cell& s) { return {c.x + s.x, c.y + s.y, c.z + s.z}; }

std::int32_t manhattan(const Cell& a, const Cell& b) {
  return std::abs(a.x - b.x) + std::abs(a.y - b.y) + std::abs(a.z - b.z);
}

double euclid2(const Cell& a, const Cell& b) {
  const double dx = a.x - b.x, dy = a.y - b.y, dz = a.z - b.z;
  return dx * dx + dy * dy + dz * dz;
}

std::uint8_t direction(const Cell& from, const Cell& to) {
  const Cell d{to.x - from.x, to.y - from.y, to.z - from.z};
  for (std::size_t k = 0; k < lockgrid::kFaceSteps.size(); ++k) {
    if (lockgrid::kFaceSteps[k] == d) return static_cast<std::uint8_t>(k);
  }
  return 0;  // not a face move: callers pass face-connected paths only
}

Genes genes_of(const Path& p) {
  Genes g;
  for (std::size_t i = 1; i < p.size(); ++i) g.push_back(direction(p[i - 1], p[i]));
  return g;
}

// A random walk that prefers moves towards the goal: an initial chromosome.
Genes goal_biased_walk(const KnownMap& map, const Cell& start, const Cell& goal, std::size_t max_len, std::mt19937_64& rng) {
  Genes g;
  Cell at = start;
  std::uniform_real_distribution<double> coin(0.0, 1.0);
  std::uniform_int_distribution<int> any(0, 5);
  while (at != goal && g.size() < max_len) {
    std::uint8_t pick;
    if (coin(rng) < 0.75) {
      std::vector<std::uint8_t> closer;
      for (std::uint8_t k = 0; k < 6; ++k) {
        const Cell n = add(at, lockgrid::kFaceSteps[k]);
        if (manhattan(n, goal) < manhattan(at, goal) && map.free(n)) closer.push_back(k);
      }
      pick = closer.empty() ? static_cast<std::uint8_t>(any(rng)) : closer[rng() % closer.size()];
    } else {
      pick = static_cast<std::uint8_t>(any(rng));
    }
    g.push_back(pick);
    const Cell n = add(at, lockgrid::kFaceSteps[pick]);
    if (map.free(n)) at = n;
  }
  return g;
}

}  // namespace

Path greedy_plan(const KnownMap& map, const Cell& start, const Cell& goal, std::mt19937_64& rng) {
  if (map.blocked(start) || map.blocked(goal)) return {};
  std::vector<std::uint8_t> visited(map.shape().cell_count(), 0);
  Path stack{start};
  visited[map.shape().index_of(start)] = 1;
  std::uniform_real_distribution<double> tie(0.0, 1.0);
  while (!stack.empty() && stack.back() != goal) {
    const Cell at = stack.back();
    Cell best{};
    double best_d = std::numeric_limits<double>::infinity(), best_tie = 0;
    for (const Cell& s : lockgrid::kFaceSteps) {
      const Cell n = add(at, s);
      if (map.blocked(n) || visited[map.shape().index_of(n)]) continue;  // free: inside the zone
      const double d = euclid2(n, goal), t = tie(rng);
      if (d < best_d || (d == best_d && t < best_tie)) {
        best = n;
        best_d = d;
        best_tie = t;
      }
    }
    if (best_d == std::numeric_limits<double>::infinity()) {
      stack.pop_back();  // dead end: back up
      continue;
    }
    visited[map.shape().index_of(best)] = 1;
    stack.push_back(best);
  }
  return stack;  // a DFS stack visits no cell twice: no loop to cut
}

GreedyGa::Decoded GreedyGa::decode(const KnownMap& map, const Cell& start, const Cell& goal, const Genes& genes) const {
  Decoded d;
  d.path.push_back(start);
  Cell at = start;
  for (std::uint8_t g : genes) {
    if (at == goal) break;
    const Cell n = add(at, lockgrid::kFaceSteps[g % 6]);
    if (map.blocked(n)) {
      ++d.violations;
      continue;
    }
    at = n;
    d.path.push_back(at);
  }
  remove_loops(d.path);
  d.fitness = static_cast<double>(moves(d.path)) + params_.goal_weight * manhattan(d.path.back(), goal) +
              params_.violation_weight * d.violations;
  return d;
}

GreedyGaResult GreedyGa::plan(const KnownMap& map, const Cell& start, const Cell& goal, std::mt19937_64& rng) const {
  GreedyGaResult r;
  r.greedy = greedy_plan(map, start, goal, rng);
  const GridShape& s = map.shape();
  const std::size_t max_len = 4 * (std::size_t{s.x()} + s.y() + s.z());
  const std::size_t n = std::max<std::uint32_t>(params_.population, 2);
  std::vector<Genes> pop;
  pop.reserve(n);
  const Genes seed_genes = params_.seed_with_greedy ? genes_of(r.greedy) : Genes{};
  std::uniform_real_distribution<double> coin(0.0, 1.0);
  std::uniform_int_distribution<int> any(0, 5);
  auto mutate = [&](Genes& g) {
    for (std::uint8_t& x : g) {
      if (coin(rng) < params_.mutation_rate) x = static_cast<std::uint8_t>(any(rng));
    }
    if (coin(rng) < params_.mutation_rate * 4 && g.size() < max_len) {
      g.insert(g.begin() + static_cast<std::ptrdiff_t>(rng() % (g.size() + 1)), static_cast<std::uint8_t>(any(rng)));
    }
    if (coin(rng) < params_.mutation_rate * 4 && !g.empty()) {
      g.erase(g.begin() + static_cast<std::ptrdiff_t>(rng() % g.size()));
    }
  };
  if (!seed_genes.empty()) pop.push_back(seed_genes);
  while (pop.size() < n / 2 && !seed_genes.empty()) {
    Genes g = seed_genes;
    mutate(g);
    pop.push_back(std::move(g));
  }
  while (pop.size() < n) pop.push_back(goal_biased_walk(map, start, goal, max_len, rng));

  std::vector<double> fit(n);
  auto evaluate = [&] {
    for (std::size_t i = 0; i < n; ++i) fit[i] = decode(map, start, goal, pop[i]).fitness;
  };
  auto tournament = [&]() -> const Genes& {
    std::size_t best = rng() % n;
    for (std::uint32_t k = 1; k < params_.tournament; ++k) {
      const std::size_t c = rng() % n;
      if (fit[c] < fit[best]) best = c;
    }
    return pop[best];
  };
  std::vector<std::size_t> order(n);
  evaluate();
  for (std::uint32_t gen = 0; gen < params_.generations; ++gen) {
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return fit[a] < fit[b]; });
    r.best_fitness.push_back(fit[order[0]]);
    std::vector<Genes> next;
    next.reserve(n);
    for (std::uint32_t e = 0; e < std::min<std::size_t>(params_.elites, n); ++e) next.push_back(pop[order[e]]);
    while (next.size() < n) {
      const Genes& a = tournament();
      const Genes& b = tournament();
      Genes child;
      if (coin(rng) < params_.crossover_rate && !a.empty() && !b.empty()) {
        const std::size_t ca = rng() % (a.size() + 1), cb = rng() % (b.size() + 1);
        child.assign(a.begin(), a.begin() + static_cast<std::ptrdiff_t>(ca));
        child.insert(child.end(), b.begin() + static_cast<std::ptrdiff_t>(cb), b.end());
        if (child.size() > max_len) child.resize(max_len);
      } else {
        child = a;
      }
      mutate(child);
      next.push_back(std::move(child));
    }
    pop = std::move(next);
    evaluate();
  }
  std::size_t best = 0;
  for (std::size_t i = 1; i < n; ++i) {
    if (fit[i] < fit[best]) best = i;
  }
  r.best_fitness.push_back(fit[best]);
  Decoded d = decode(map, start, goal, pop[best]);
  r.ga = d.path;
  const bool ga_ok = d.violations == 0 && is_valid_plan(map, d.path, start, goal);
  if (ga_ok && (r.greedy.empty() || moves(d.path) < moves(r.greedy))) {
    r.path = d.path;
    r.ga_won = true;
  } else {
    r.path = r.greedy;
  }
  return r;
}

}  // namespace swarmgrid::baselines
