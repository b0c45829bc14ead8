#pragma once
// What the replay page draws (app/viewer/page.html), as `swarmgrid view` gathers it from a recording
// (view_recording.cpp) or from a MAPF result file (view_mapf.cpp) before it writes the page
// (view_command.cpp). Cells are already shifted to the kept box's corner, flattened x,y,z; -1,-1,-1 marks a
// drone absent or outside the box.

#include <array>
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "view_command.hpp"

namespace swarmgrid::app {

// The box kept (--region), in the zone's cells: inclusive bounds.
struct Box {
  std::array<std::int64_t, 3> lo{}, hi{};
  bool contains(std::int64_t x, std::int64_t y, std::int64_t z) const {
    return x >= lo[0] && x <= hi[0] && y >= lo[1] && y <= hi[1] && z >= lo[2] && z <= hi[2];
  }
  // "x,y,z" shifted to the box's corner.
  void write(std::ostream& out, std::int64_t x, std::int64_t y, std::int64_t z) const { out << x - lo[0] << ',' << y - lo[1] << ',' << z - lo[2]; }
};
// The zone's box cut down to --region; throws for a region that leaves nothing.
Box kept_box(const std::array<std::int64_t, 3>& zone, const std::vector<std::int32_t>& region);

struct PageEvent {
  std::int64_t tick = 0;
  bool collision = false;  // else a near miss
  std::int64_t x = 0, y = 0, z = 0;
  std::string what;
};

struct PageData {
  std::string name;
  std::int64_t seed = -1;  // -1: none (a MAPF result)
  int version = 1;  // the recording's version (1: no states, no held cells); a MAPF result shows as 2 without held cells
  std::int64_t zone[3] = {0, 0, 0};
  std::size_t drones = 0;
  std::string statics, destinations;  // flattened cells
  // Per kept tick: its number, the drones' cells, their states (one letter each, page.html's STATES), the
  // cells they held beside their own (none when has_held is false), the birds (id,x,y,z each).
  std::vector<std::string> ticks, pos, states, held, birds;
  bool has_held = false;
  std::vector<PageEvent> events;
};

// Adds a tick's size to the page's and refuses the page past kMaxEntityTicks or kMaxPageBytes (less the
// `fixed` bytes of the scripts), with the hint of --every and --region; `where` names the input's line.
class PageBudget {
 public:
  PageBudget(std::string path, std::uint64_t fixed) : path_(std::move(path)), bytes_(fixed) {}
  void add(std::uint64_t entities, std::uint64_t bytes, std::size_t line);

 private:
  std::string path_;
  std::uint64_t entity_ticks_ = 0, bytes_ = 0;
};

PageData recording_page_data(const ViewOptions& o, std::uint64_t fixed_bytes);
PageData mapf_page_data(const ViewOptions& o, std::uint64_t fixed_bytes);

}  // namespace swarmgrid::app
