// `ga`: greedy + GA (Silva Arantes et al.), offline plans by a genetic algorithm seeded with greedy paths
// (baselines/greedy_ga.hpp), flown by the offline planners' pilot (planned_pilot.hpp).
#include <random>

#include "planned_pilot.hpp"
#include "swarmgrid/approaches/approach.hpp"
#include "swarmgrid/baselines/greedy_ga.hpp"

namespace swarmgrid::approaches {

namespace {

using baselines::KnownMap;
using baselines::Path;
using runtime::Cell;

class Ga final : public Approach {
 public:
  std::string_view name() const noexcept override { return "ga"; }
  std::string_view summary() const noexcept override {
    return "greedy + GA (Silva Arantes et al.): offline plans, a genetic algorithm seeded with greedy paths";
  }
  std::vector<Parameter> parameters() override {
    return {{"population", "", "greedy+GA: population", &params_.population},
            {"generations", "ga-generations", "greedy+GA: GA generations per plan", &params_.generations, 1, 100000}};
  }
  std::unique_ptr<runtime::Pilot> pilot(const runtime::Scenario& s, const runtime::RunConfig&) const override {
    const baselines::GaParams params = params_;
    auto planner = [params](const KnownMap& map, const Cell& from, const Cell& goal, std::uint64_t seed) {
      std::mt19937_64 rng(seed);
      return baselines::GreedyGa(params).plan(map, from, goal, rng).path;
    };
    return std::make_unique<offline::PlannedPilot>(planner, /*tag=*/2, /*replan_on_birds=*/false, s);
  }

 private:
  baselines::GaParams params_;
};

}  // namespace

std::unique_ptr<Approach> make_ga() { return std::make_unique<Ga>(); }

}  // namespace swarmgrid::approaches
