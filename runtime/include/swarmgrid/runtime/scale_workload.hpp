#pragma once
// The scale workload (DESIGN.md "Lifelong flight"), the scenario `swarmgrid scale` flies: a cubic zone of
// side ceil((drones / 0.02)^(1/3)) (drones on ~2% of the cells), static obstacles on 2% of the cells,
// drones / 2 birds moving every 5 ticks, sensing range 2, the paper's queries and avoidance parameters,
// lifelong destinations, so every tick carries the same load.
//
// Drawn from the seed by counter-based hashes (agents/draws.hpp), so a workload is a pure function of
// (drones, seed): the same cells whatever the machine. Starts are unique and off the static obstacles; a
// drone's first destination is World::lifelong_destination(drone, 0), the next ones follow on arrival.
// The generator holds one bit per cell beside the scenario (the cells taken so far); it checks what
// validate() would and needs no search: at 2% obstacle density a cell walled in on all six sides has
// probability 0.02^6, and a drone bound for one would wander, not fail.

#include <cstddef>
#include <cstdint>

#include "swarmgrid/runtime/scenario.hpp"

namespace swarmgrid::runtime {

// The zone's side for `drones` drones: the least side with side^3 * 0.02 >= drones.
std::uint32_t scale_zone_side(std::size_t drones);

// `max_ticks` ticks of the workload for `drones` drones (at least 1). Throws std::invalid_argument for
// 0 drones or a zone beyond 2^32 - 2 cells.
Scenario scale_workload(std::size_t drones, std::uint64_t seed, std::uint32_t max_ticks);

}  // namespace swarmgrid::runtime
