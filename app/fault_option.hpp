#pragma once
// `--fault KIND=RATE[,...]` (runtime/faults.hpp), the same option on run, experiment and scale: the spec is
// checked as it is parsed, so that a bad one is refused with CLI11's exit 2 and a message naming the item.

#include <CLI/CLI.hpp>

#include <string>

namespace swarmgrid::app {

CLI::Option* add_fault_option(CLI::App* cmd, std::string& spec);

}  // namespace swarmgrid::app
