#pragma once
// `swarmgrid view RECORDING -o PAGE.html`: one self-contained HTML page (no server, no network: it opens
// from disk) that replays a recording made with --trajectories (runtime/recording.hpp, versions 1 and 2),
// or a MAPF result file (`run --result`, runtime/movingai.hpp; its map seen from above), in 3D, with three.js and its orbit controls from Debian's libjs-three inlined at write time, and the
// collisions and near misses the offline judge finds (runtime/validate.hpp) marked by tick. The page
// (app/viewer/page.html, compiled in) is described in docs/viewer.md.
//
// Bounded: a recording of more than kMaxEntityTicks entity-ticks, or a page over kMaxPageBytes, is refused
// with its size and a hint (--every K keeps every K-th tick, --region keeps a box of the zone); the page is
// written under a temporary name and renamed only when complete.

#include <CLI/CLI.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace swarmgrid::app {

inline constexpr std::uint64_t kMaxEntityTicks = 100'000'000;
inline constexpr std::uint64_t kMaxPageBytes = 200ull << 20;

struct ViewOptions {
  std::string recording;
  std::string out;
  std::uint32_t every = 1;           // keep every K-th tick
  std::vector<std::int32_t> region;  // x0,y0,z0,x1,y1,z1 (inclusive), or empty for the whole zone
  std::string map;                   // a MAPF result file's map (default: its map_file=, beside it)
  std::string three_dir;             // where three.min.js is (default: $SWARMGRID_THREE_DIR, else Debian's)
};

CLI::App* add_view_command(CLI::App& app, ViewOptions& o);
// Writes the page; returns the exit code (throws std::runtime_error for a recording or page it refuses).
int run_view(const ViewOptions& o);

}  // namespace swarmgrid::app
