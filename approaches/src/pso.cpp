// `pso`: PSO (Sujit & Beard), offline plans by particle swarm optimisation (baselines/pso.hpp), flown by the
// offline planners' pilot (planned_pilot.hpp); a drone plans again on detecting a bird.
#include <random>

#include "planned_pilot.hpp"
#include "swarmgrid/approaches/approach.hpp"
#include "swarmgrid/baselines/pso.hpp"

namespace swarmgrid::approaches {

namespace {

using baselines::KnownMap;
using baselines::Path;
using runtime::Cell;

class Pso final : public Approach {
 public:
  std::string_view name() const noexcept override { return "pso"; }
  std::string_view summary() const noexcept override {
    return "PSO (Sujit & Beard): offline plans by particle swarm optimisation, replanned on detecting a bird";
  }
  std::vector<Parameter> parameters() override {
    return {{"particles", "", "PSO: particles per plan", &params_.particles},
            {"iterations", "pso-iterations", "PSO: iterations per plan", &params_.iterations, 1, 100000},
            {"waypoints", "", "PSO: waypoints per path", &params_.waypoints}};
  }
  std::unique_ptr<runtime::Pilot> pilot(const runtime::Scenario& s, const runtime::RunConfig&) const override {
    const baselines::PsoParams params = params_;
    auto planner = [params](const KnownMap& map, const Cell& from, const Cell& goal, std::uint64_t seed) {
      std::mt19937_64 rng(seed);
      return baselines::PsoPlanner(params).plan(map, from, goal, rng).path;
    };
    return std::make_unique<offline::PlannedPilot>(planner, /*tag=*/1, /*replan_on_birds=*/true, s);
  }

 private:
  baselines::PsoParams params_;
};

}  // namespace

std::unique_ptr<Approach> make_pso() { return std::make_unique<Pso>(); }

}  // namespace swarmgrid::approaches
