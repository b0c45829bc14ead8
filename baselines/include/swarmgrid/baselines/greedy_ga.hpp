#pragma once
// Greedy heuristic + genetic algorithm, after Silva Arantes, Silva Arantes, Motta Toledo and Williams,
// "Heuristic and Genetic Algorithm Approaches for UAV Path Planning under Critical Situation" (IJAIT 2017).
// Their planner runs a greedy heuristic and a GA on the same problem and flies the better of the two plans;
// here both plan one drone's route from its start to its destination on the map known at takeoff (the
// static obstacles), offline, knowing nothing of the other drones or of the birds (docs/baselines.md says
// what is taken from the paper and what had to be chosen).
//
// Greedy: a depth-first walk that always takes the free, unvisited face neighbour closest (Euclidean) to
// the goal, ties by the seed, and backs up at a dead end; it finds a path whenever one exists. Loops cut.
// GA: a chromosome is a sequence of face moves (genes 0..5 = kFaceSteps). Decoding flies it from the start:
// a move into a blocked cell or out of the zone is not made and counts as a violation; decoding stops at
// the goal; loops are cut. Fitness (lower is better) = moves + goal_weight * Manhattan distance left +
// violation_weight * violations. Population: the greedy plan's moves, mutants of it and goal-biased random
// walks; tournament selection, one-point crossover with a cut in each parent (lengths vary), point /
// insert / delete mutation, elitism. The GA's best is flown if it reaches the goal with no violation and is
// shorter than the greedy plan; otherwise the greedy plan is.

#include <cstdint>
#include <random>
#include <vector>

#include "swarmgrid/baselines/grid_map.hpp"

namespace swarmgrid::baselines {

struct GaParams {
  std::uint32_t population = 40;
  std::uint32_t generations = 60;
  std::uint32_t tournament = 3;
  std::uint32_t elites = 2;
  double crossover_rate = 0.9;
  double mutation_rate = 0.08;   // per gene; an insertion or deletion with the same rate per chromosome
  double goal_weight = 4.0;      // per cell of Manhattan distance left to the goal
  double violation_weight = 20.0;
  bool seed_with_greedy = true;  // false: the initial population is goal-biased random walks only
};

struct GreedyGaResult {
  Path path;               // empty if neither planner reached the goal
  Path greedy;             // the greedy plan (empty if the goal is unreachable)
  Path ga;                 // the GA's best, decoded (it may stop short of the goal)
  bool ga_won = false;     // the GA's plan was flown
  std::vector<double> best_fitness;  // per generation, the population's best (non-increasing: elitism)
};

// The greedy heuristic alone. Empty if the goal is unreachable on `map`.
Path greedy_plan(const KnownMap& map, const Cell& start, const Cell& goal, std::mt19937_64& rng);

class GreedyGa {
 public:
  explicit GreedyGa(GaParams params = {}) : params_(params) {}
  GreedyGaResult plan(const KnownMap& map, const Cell& start, const Cell& goal, std::mt19937_64& rng) const;

  // Decoding and fitness of one chromosome (exposed for the tests).
  struct Decoded {
    Path path;
    std::uint32_t violations = 0;
    double fitness = 0;
  };
  Decoded decode(const KnownMap& map, const Cell& start, const Cell& goal, const std::vector<std::uint8_t>& genes) const;

 private:
  GaParams params_;
};

}  // namespace swarmgrid::baselines
