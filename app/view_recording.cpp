// A recording's page data (view_data.hpp): the first run of a file written by --trajectories
// (runtime/recording.hpp, versions 1 and 2), and the collisions and near misses the offline judge finds.
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "swarmgrid/runtime/validate.hpp"
#include "view_data.hpp"

namespace swarmgrid::app {

namespace {

void write_cell(std::ostream& out, const nlohmann::json& c, const Box& box) {
  box.write(out, c.at(0).get<std::int64_t>(), c.at(1).get<std::int64_t>(), c.at(2).get<std::int64_t>());
}

bool inside(const nlohmann::json& c, const Box& box) {
  return box.contains(c.at(0).get<std::int64_t>(), c.at(1).get<std::int64_t>(), c.at(2).get<std::int64_t>());
}

// Each cell of a per-drone list flattened to x,y,z, shifted to the box's corner; -1,-1,-1 for a null or a
// cell outside the box.
void write_cells(std::ostream& out, const nlohmann::json& cells, const Box& box) {
  for (std::size_t d = 0; d < cells.size(); ++d) {
    out << (d ? "," : "");
    if (cells[d].is_null() || !inside(cells[d], box)) {
      out << "-1,-1,-1";
    } else {
      write_cell(out, cells[d], box);
    }
  }
}

}  // namespace

PageData recording_page_data(const ViewOptions& o, std::uint64_t fixed_bytes) {
  // The judge's collisions and near misses (its problems are what the page marks, not a refusal).
  // It throws, naming the line, for text that is not a recording, before the page is begun: the lines read
  // below have all been parsed once.
  std::vector<runtime::RecordingEvent> events;
  {
    std::ifstream in(o.recording);
    std::ostringstream report;
    events = runtime::validate_recording(in, o.recording, report, true).events;
  }

  std::ifstream in(o.recording);
  if (!in) throw std::runtime_error(o.recording + ": cannot read the recording");
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(o.recording + ":1: empty, not a recording");
  const auto parse = [&](std::size_t no) {
    try {
      return nlohmann::json::parse(line);
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error(o.recording + ":" + std::to_string(no) + ": not a recording line (" + e.what() + ")");
    }
  };
  const nlohmann::json header = parse(1);
  if (!header.contains("zone")) throw std::runtime_error(o.recording + ":1: not a recording header (no zone)");
  const Box box = kept_box({header.at("zone").at(0).get<std::int64_t>(), header.at("zone").at(1).get<std::int64_t>(), header.at("zone").at(2).get<std::int64_t>()},
                           o.region);
  PageData d;
  d.name = header.value("experiment", std::string("recording"));
  d.seed = header.value("seed", 0);
  d.version = header.value("version", 1);
  for (std::size_t k = 0; k < 3; ++k) d.zone[k] = box.hi[k] - box.lo[k] + 1;
  const auto& destinations = header.at("destinations");
  d.drones = destinations.size();
  std::ostringstream statics, dest;
  bool first = true;
  for (const auto& c : header.at("static_obstacles")) {
    if (!inside(c, box)) continue;
    statics << (first ? "" : ",");
    write_cell(statics, c, box);
    first = false;
  }
  for (std::size_t i = 0; i < d.drones; ++i) {
    dest << (i ? "," : "");
    write_cell(dest, destinations[i], box);
  }
  d.statics = statics.str();
  d.destinations = dest.str();

  // Per kept tick: the drones' cells (-1 when absent or outside the box), states, held cells and birds.
  PageBudget budget(o.recording, fixed_bytes + d.statics.size() + d.destinations.size());
  std::size_t line_no = 1, index = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    const nlohmann::json j = parse(line_no);
    if (j.contains("zone")) break;  // the next run's header: the page shows the first run
    if (index++ % o.every != 0) continue;
    const auto& ds = j.at("drones");
    const auto& bs = j.at("birds");
    std::ostringstream p, h, b;
    write_cells(p, ds, box);
    if (j.contains("held")) {
      d.has_held = true;
      write_cells(h, j.at("held"), box);
    }
    bool first_bird = true;
    for (const auto& bird : bs) {
      if (!inside(bird.at("at"), box)) continue;
      b << (first_bird ? "" : ",") << bird.at("id").get<std::int64_t>() << ',';
      write_cell(b, bird.at("at"), box);
      first_bird = false;
    }
    d.ticks.push_back(std::to_string(j.value("tick", static_cast<std::int64_t>(index - 1))));
    d.pos.push_back(p.str());
    d.states.push_back(j.contains("states") ? j.at("states").get<std::string>() : std::string(ds.size(), 'f'));
    d.held.push_back(h.str());
    d.birds.push_back(b.str());
    budget.add(ds.size() + bs.size(), d.pos.back().size() + d.held.back().size() + d.birds.back().size() + d.states.back().size() + 16, line_no);
  }
  if (d.ticks.empty()) throw std::runtime_error(o.recording + ": no tick after the header");
  for (const runtime::RecordingEvent& e : events) {
    if (!box.contains(e.at[0], e.at[1], e.at[2])) continue;
    d.events.push_back({e.tick, e.collision, e.at[0] - box.lo[0], e.at[1] - box.lo[1], e.at[2] - box.lo[2], e.what});
  }
  return d;
}

}  // namespace swarmgrid::app
