#include "swarmgrid/baselines/sampling.hpp"

#include <memory>
#include <mutex>

#include <ompl/base/MotionValidator.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/terminationconditions/IterationTerminationCondition.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/rrt/RRT.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

namespace swarmgrid::baselines {

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

Eigen::Vector3d point_of(const ob::State* s) {
  const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
  return {v->values[0], v->values[1], v->values[2]};
}

// The exact motion validator: a segment is valid iff every cell it touches is free (grid_map.hpp).
class VoxelMotionValidator final : public ob::MotionValidator {
 public:
  VoxelMotionValidator(ob::SpaceInformation* si, const KnownMap& map) : ob::MotionValidator(si), map_(map) {}

  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const bool ok = segment_free(map_, point_of(s1), point_of(s2));
    (ok ? valid_ : invalid_)++;
    return ok;
  }
  // Used by planners that extend up to an obstacle (not RRT or RRT*): on an invalid motion it reports s1
  // as the last valid state, which is correct but gives away the free part of the segment.
  bool checkMotion(const ob::State* s1, const ob::State* s2, std::pair<ob::State*, double>& last_valid) const override {
    if (checkMotion(s1, s2)) return true;
    if (last_valid.first) si_->copyState(last_valid.first, s1);
    last_valid.second = 0;
    return false;
  }

 private:
  const KnownMap& map_;
};

// OMPL keeps the RNGs of its planners and samplers protected; these subclasses only reseed them, so that a
// plan depends on the run's seed and the drone, not on how many RNGs the process created before.
class SeededSampler final : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint32_t seed) : ob::RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed);
  }
};

class SeededRrt final : public og::RRT {
 public:
  SeededRrt(const ob::SpaceInformationPtr& si, std::uint32_t seed) : og::RRT(si) { rng_.setLocalSeed(seed); }
};

class SeededRrtStar final : public og::RRTstar {
 public:
  SeededRrtStar(const ob::SpaceInformationPtr& si, std::uint32_t seed) : og::RRTstar(si) { rng_.setLocalSeed(seed); }
};

std::uint32_t mix32(std::uint64_t x) {
  x ^= x >> 33;
  x *= 0xff51afd7ed558ccdULL;
  x ^= x >> 33;
  x *= 0xc4ceb9fe1a85ec53ULL;
  x ^= x >> 33;
  return static_cast<std::uint32_t>(x);
}

}  // namespace

void set_process_seed(std::uint32_t seed) {
  static std::once_flag once;
  std::call_once(once, [seed] {
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    ompl::RNG::setSeed(seed);
  });
}

SamplingResult plan_sampling(const KnownMap& map, const Cell& start, const Cell& goal, const SamplingParams& params,
                             std::uint64_t seed) {
  set_process_seed(1);  // a no-op if the application seeded OMPL already; local seeds below decide the plan
  SamplingResult r;
  if (map.blocked(start) || map.blocked(goal)) return r;
  const GridShape& shape = map.shape();
  auto space = std::make_shared<ob::RealVectorStateSpace>(3);
  ob::RealVectorBounds bounds(3);
  const double side[3] = {static_cast<double>(shape.x()), static_cast<double>(shape.y()), static_cast<double>(shape.z())};
  for (unsigned i = 0; i < 3; ++i) {
    bounds.setLow(i, 0.0);
    bounds.setHigh(i, side[i] - 1e-9);  // [0, side): the upper face belongs to no cell
  }
  space->setBounds(bounds);
  const std::uint32_t sampler_seed = mix32(seed * 2 + 1), planner_seed = mix32(seed * 2 + 2);
  space->setStateSamplerAllocator(
      [sampler_seed](const ob::StateSpace* s) { return std::make_shared<SeededSampler>(s, sampler_seed); });
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker([&map, &shape](const ob::State* s) { return map.free(cell_at(shape, point_of(s))); });
  si->setMotionValidator(std::make_shared<VoxelMotionValidator>(si.get(), map));
  si->setup();

  ob::ScopedState<ob::RealVectorStateSpace> from(space), to(space);
  const Eigen::Vector3d a = centre(start), b = centre(goal);
  for (unsigned i = 0; i < 3; ++i) {
    from[i] = a[static_cast<Eigen::Index>(i)];
    to[i] = b[static_cast<Eigen::Index>(i)];
  }
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  pdef->setStartAndGoalStates(from, to, 0.5);  // within 0.5 of the centre: inside the goal cell
  pdef->setOptimizationObjective(std::make_shared<ob::PathLengthOptimizationObjective>(si));

  ob::PlannerPtr planner;
  if (params.planner == SamplingPlanner::rrt) {
    auto p = std::make_shared<SeededRrt>(si, planner_seed);
    if (params.range > 0) p->setRange(params.range);
    p->setGoalBias(params.goal_bias);
    planner = p;
  } else {
    auto p = std::make_shared<SeededRrtStar>(si, planner_seed);
    if (params.range > 0) p->setRange(params.range);
    p->setGoalBias(params.goal_bias);
    planner = p;
  }
  planner->setProblemDefinition(pdef);
  planner->setup();
  ob::IterationTerminationCondition iterations(params.iterations);
  const ob::PlannerStatus status = planner->solve(iterations);
  r.exact = status == ob::PlannerStatus::EXACT_SOLUTION && pdef->hasExactSolution();
  if (!r.exact) return r;  // an approximate solution is a failure to plan
  auto* path = pdef->getSolutionPath()->as<og::PathGeometric>();
  std::vector<Eigen::Vector3d> points;
  for (const ob::State* s : path->getStates()) points.push_back(point_of(s));
  r.states = points.size();
  r.continuous_length = path->length();
  points.push_back(b);  // the path ends within 0.5 of the goal's centre, in its cell: finish at the centre
  r.path = polyline_to_path(shape, points);
  remove_loops(r.path);
  if (!is_valid_plan(map, r.path, start, goal)) r.path.clear();  // cannot happen (see the header); checked anyway
  return r;
}

}  // namespace swarmgrid::baselines
