// `rrt` and `rrtstar`: RRT and RRT* through OMPL (baselines/sampling.hpp), offline plans flown by the offline
// planners' pilot (planned_pilot.hpp), each with its own budget of iterations.
#include "planned_pilot.hpp"
#include "swarmgrid/approaches/approach.hpp"
#include "swarmgrid/baselines/sampling.hpp"

namespace swarmgrid::approaches {

namespace {

using baselines::KnownMap;
using baselines::Path;
using runtime::Cell;

class Sampling final : public Approach {
 public:
  Sampling(baselines::SamplingPlanner planner, std::uint32_t iterations) : params_{planner, iterations} {}
  bool star() const noexcept { return params_.planner == baselines::SamplingPlanner::rrt_star; }
  std::string_view name() const noexcept override { return star() ? "rrtstar" : "rrt"; }
  std::string_view summary() const noexcept override {
    return star() ? "RRT* (OMPL): offline plans, asymptotically optimal, a fixed budget of iterations"
                  : "RRT (OMPL): offline plans, the first path found";
  }
  std::vector<Parameter> parameters() override {
    return {star() ? Parameter{"iterations", "rrtstar-iterations", "RRT*: exactly this many iterations per plan", &params_.iterations, 1,
                               10000000}
                   : Parameter{"iterations", "rrt-iterations", "RRT: at most this many iterations per plan", &params_.iterations, 1,
                               10000000}};
  }
  std::unique_ptr<runtime::Pilot> pilot(const runtime::Scenario& s, const runtime::RunConfig&) const override {
    const baselines::SamplingParams params = params_;
    auto planner = [params](const KnownMap& map, const Cell& from, const Cell& goal, std::uint64_t seed) {
      return baselines::plan_sampling(map, from, goal, params, seed).path;
    };
    return std::make_unique<offline::PlannedPilot>(planner, /*tag=*/star() ? 4 : 3, /*replan_on_birds=*/false, s);
  }

 private:
  baselines::SamplingParams params_;
};

}  // namespace

std::unique_ptr<Approach> make_rrt() { return std::make_unique<Sampling>(baselines::SamplingPlanner::rrt, 5000); }
std::unique_ptr<Approach> make_rrtstar() { return std::make_unique<Sampling>(baselines::SamplingPlanner::rrt_star, 1500); }

}  // namespace swarmgrid::approaches
