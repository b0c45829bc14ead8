// `swarmgrid view` (view_command.hpp).
#include "view_command.hpp"

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "outputs.hpp"
#include "swarmgrid/runtime/validate.hpp"
#include "viewer_page.hpp"

namespace swarmgrid::app {

namespace {

namespace fs = std::filesystem;

std::string read_file(const fs::path& p, const std::string& hint) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error(p.string() + ": not found (" + hint + ")");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The box kept (--region), in the zone's cells: inclusive bounds.
struct Box {
  std::array<std::int64_t, 3> lo{}, hi{};
  bool contains(const nlohmann::json& c) const {
    for (std::size_t k = 0; k < 3; ++k) {
      const std::int64_t v = c.at(k).get<std::int64_t>();
      if (v < lo[k] || v > hi[k]) return false;
    }
    return true;
  }
};

// "[x,y,z]" shifted to the box's corner.
void write_cell(std::ostream& out, const nlohmann::json& c, const Box& box) {
  out << c.at(0).get<std::int64_t>() - box.lo[0] << ',' << c.at(1).get<std::int64_t>() - box.lo[1] << ',' << c.at(2).get<std::int64_t>() - box.lo[2];
}

// Each cell of a per-drone list flattened to x,y,z, shifted to the box's corner; -1,-1,-1 for a null or a
// cell outside the box.
void write_cells(std::ostream& out, const nlohmann::json& cells, const Box& box) {
  for (std::size_t d = 0; d < cells.size(); ++d) {
    out << (d ? "," : "");
    if (cells[d].is_null() || !box.contains(cells[d])) {
      out << "-1,-1,-1";
    } else {
      write_cell(out, cells[d], box);
    }
  }
}

std::string too_large(const std::string& what) {
  return what + ": keep every K-th tick with --every K, or a box of the zone with --region x0,y0,z0,x1,y1,z1";
}

}  // namespace

CLI::App* add_view_command(CLI::App& app, ViewOptions& o) {
  auto* cmd = app.add_subcommand("view", "write a self-contained HTML page that replays a recording (--trajectories) in 3D (docs/viewer.md)");
  cmd->add_option("recording", o.recording, "a file written by --trajectories")->required()->check(CLI::ExistingFile);
  cmd->add_option("-o,--out", o.out, "the page to write (HTML)")->required();
  cmd->add_option("--every", o.every, "keep every K-th tick")->check(CLI::Range(1u, 1000000u))->capture_default_str();
  cmd->add_option("--region", o.region, "keep the cells from x0,y0,z0 to x1,y1,z1 (inclusive)")->delimiter(',')->expected(6);
  cmd->add_option("--three-dir", o.three_dir, "the directory of three.min.js (default: $SWARMGRID_THREE_DIR, else /usr/share/javascript/three)");
  return cmd;
}

static int write_page(const ViewOptions& o) {
  // three.js and its orbit controls, inlined.
  fs::path three = o.three_dir;
  if (three.empty()) {
    const char* env = std::getenv("SWARMGRID_THREE_DIR");
    three = env && *env ? env : "/usr/share/javascript/three";
  }
  const std::string hint = "three.js is Debian's libjs-three: apt-get install libjs-three, or give its directory with --three-dir";
  const std::string three_js = read_file(three / "three.min.js", hint);
  const std::string controls_js = read_file(three / "examples/js/controls/OrbitControls.js", hint);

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
  Box box;
  for (std::size_t k = 0; k < 3; ++k) box.hi[k] = header.at("zone").at(k).get<std::int64_t>() - 1;
  if (!o.region.empty()) {
    for (std::size_t k = 0; k < 3; ++k) {
      box.lo[k] = std::max<std::int64_t>(box.lo[k], o.region[k]);
      box.hi[k] = std::min<std::int64_t>(box.hi[k], o.region[k + 3]);
      if (box.lo[k] > box.hi[k]) throw std::runtime_error("--region: an empty box along axis " + std::to_string(k));
    }
  }
  const auto& destinations = header.at("destinations");
  const std::size_t drones = destinations.size();

  const fs::path out_path(o.out);
  Outputs outputs(out_path.parent_path().empty() ? "." : out_path.parent_path().string());
  std::ofstream page = outputs.open(out_path.filename().string());
  const std::string_view tmpl = kViewerPage;
  const auto put = [&](std::string_view marker, const std::string& text, std::size_t& from) {
    const std::size_t at = tmpl.find(marker, from);
    page << tmpl.substr(from, at - from) << text;
    from = at + marker.size();
  };
  std::size_t from = 0;
  put("/*THREE_JS*/", three_js, from);
  put("/*ORBIT_CONTROLS*/", controls_js, from);
  const std::size_t data_at = tmpl.find("/*RECORDING_DATA*/", from);
  page << tmpl.substr(from, data_at - from);

  // The data, streamed: header fields, then per kept tick the drones' cells (-1 when absent or outside the
  // box), states, held cells and birds.
  page << "{\"name\":" << nlohmann::json(header.value("experiment", std::string("recording"))).dump() << ",\"seed\":" << header.value("seed", 0)
       << ",\"version\":" << header.value("version", 1) << ",\"zone\":[" << box.hi[0] - box.lo[0] + 1 << ',' << box.hi[1] - box.lo[1] + 1 << ','
       << box.hi[2] - box.lo[2] + 1 << "],\"drones\":" << drones << ",\"statics\":[";
  bool first = true;
  for (const auto& c : header.at("static_obstacles")) {
    if (!box.contains(c)) continue;
    page << (first ? "" : ",");
    write_cell(page, c, box);
    first = false;
  }
  page << "],\"destinations\":[";
  for (std::size_t d = 0; d < drones; ++d) {
    page << (d ? "," : "");
    write_cell(page, destinations[d], box);
  }
  std::vector<std::string> ticks, pos, states, held, birds;
  std::uint64_t entity_ticks = 0, bytes = 0;
  std::size_t line_no = 1, index = 0;
  bool has_held = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    const nlohmann::json j = parse(line_no);
    if (j.contains("zone")) break;  // the next run's header: the page shows the first run
    if (index++ % o.every != 0) continue;
    const auto& ds = j.at("drones");
    const auto& bs = j.at("birds");
    entity_ticks += ds.size() + bs.size();
    if (entity_ticks > kMaxEntityTicks) {
      throw std::runtime_error(too_large(o.recording + ": more than " + std::to_string(kMaxEntityTicks) + " entity-ticks by line " + std::to_string(line_no)));
    }
    std::ostringstream p, h, b;
    write_cells(p, ds, box);
    if (j.contains("held")) {
      has_held = true;
      write_cells(h, j.at("held"), box);
    }
    bool first_bird = true;
    for (const auto& bird : bs) {
      if (!box.contains(bird.at("at"))) continue;
      b << (first_bird ? "" : ",") << bird.at("id").get<std::int64_t>() << ',';
      write_cell(b, bird.at("at"), box);
      first_bird = false;
    }
    ticks.push_back(std::to_string(j.value("tick", static_cast<std::int64_t>(index - 1))));
    pos.push_back(p.str());
    states.push_back(j.contains("states") ? j.at("states").get<std::string>() : std::string(ds.size(), 'f'));
    held.push_back(h.str());
    birds.push_back(b.str());
    bytes += pos.back().size() + held.back().size() + birds.back().size() + states.back().size() + 16;
    if (bytes + three_js.size() > kMaxPageBytes) {
      throw std::runtime_error(too_large(o.recording + ": the page would exceed " + std::to_string(kMaxPageBytes >> 20) + " MB by line " + std::to_string(line_no)));
    }
  }
  if (ticks.empty()) throw std::runtime_error(o.recording + ": no tick after the header");
  const auto list = [&](const char* key, const std::vector<std::string>& rows, bool arrays, bool quoted) {
    page << ",\"" << key << "\":[";
    for (std::size_t i = 0; i < rows.size(); ++i) {
      page << (i ? "," : "") << (arrays ? "[" : quoted ? "\"" : "") << rows[i] << (arrays ? "]" : quoted ? "\"" : "");
    }
    page << ']';
  };
  page << ']';
  list("ticks", ticks, false, false);
  list("pos", pos, true, false);
  list("states", states, false, true);
  if (has_held) {
    list("held", held, true, false);
  } else {
    page << ",\"held\":null";
  }
  list("birds", birds, true, false);
  page << ",\"events\":[";
  first = true;
  for (const runtime::RecordingEvent& e : events) {
    const bool inside = e.at[0] >= box.lo[0] && e.at[0] <= box.hi[0] && e.at[1] >= box.lo[1] && e.at[1] <= box.hi[1] && e.at[2] >= box.lo[2] &&
                        e.at[2] <= box.hi[2];
    if (!inside) continue;
    page << (first ? "" : ",") << '[' << e.tick << ',' << (e.collision ? 1 : 0) << ',' << e.at[0] - box.lo[0] << ',' << e.at[1] - box.lo[1] << ','
         << e.at[2] - box.lo[2] << ',' << nlohmann::json(e.what).dump() << ']';
    first = false;
  }
  page << "]}";
  page << tmpl.substr(data_at + std::string_view("/*RECORDING_DATA*/").size());
  page.close();
  if (!page) throw std::runtime_error(o.out + ": cannot write");
  outputs.commit();
  std::printf("wrote %s: %zu ticks of %zu drones, %zu events\n", o.out.c_str(), ticks.size(), drones, events.size());
  return 0;
}

int run_view(const ViewOptions& o) {
  try {
    return write_page(o);
  } catch (const nlohmann::json::exception& e) {  // a field the page needs missing or of another type
    throw std::runtime_error(o.recording + ": not a recording the viewer can read (" + e.what() + ")");
  }
}

}  // namespace swarmgrid::app
