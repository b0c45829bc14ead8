// `--fault` (fault_option.hpp).
#include "fault_option.hpp"

#include <stdexcept>

#include "swarmgrid/runtime/faults.hpp"

namespace swarmgrid::app {

CLI::Option* add_fault_option(CLI::App* cmd, std::string& spec) {
  return cmd
      ->add_option("--fault", spec,
                   "inject faults, KIND=RATE[,...] per entity per tick, each a function of (seed, tick, entity, fault): drop-loc, "
                   "delay-loc, dup-loc, reorder, drop-sobs, drop-mobs, noise, stall, fail, slow-worker (docs/reliability.md)")
      ->type_name("KIND=RATE,...")
      ->check([](const std::string& s) {
        try {
          (void)runtime::FaultPlan::parse(s);
          return std::string();
        } catch (const std::invalid_argument& e) {
          return std::string(e.what());
        }
      });
}

}  // namespace swarmgrid::app
