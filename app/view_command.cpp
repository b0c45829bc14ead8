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
#include "view_data.hpp"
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

std::string too_large(const std::string& what) {
  return what + ": keep every K-th tick with --every K, or a box of the zone with --region x0,y0,z0,x1,y1,z1";
}

// A result file's first line is "agents=..."; a recording's is a JSON object.
bool is_mapf_result(const std::string& path) {
  std::ifstream in(path);
  std::string first;
  return std::getline(in, first) && first.rfind("agents=", 0) == 0;
}

}  // namespace

Box kept_box(const std::array<std::int64_t, 3>& zone, const std::vector<std::int32_t>& region) {
  Box box;
  for (std::size_t k = 0; k < 3; ++k) box.hi[k] = zone[k] - 1;
  if (!region.empty()) {
    for (std::size_t k = 0; k < 3; ++k) {
      box.lo[k] = std::max<std::int64_t>(box.lo[k], region[k]);
      box.hi[k] = std::min<std::int64_t>(box.hi[k], region[k + 3]);
      if (box.lo[k] > box.hi[k]) throw std::runtime_error("--region: an empty box along axis " + std::to_string(k));
    }
  }
  return box;
}

void PageBudget::add(std::uint64_t entities, std::uint64_t bytes, std::size_t line) {
  entity_ticks_ += entities;
  bytes_ += bytes;
  if (entity_ticks_ > kMaxEntityTicks) {
    throw std::runtime_error(too_large(path_ + ": more than " + std::to_string(kMaxEntityTicks) + " entity-ticks by line " + std::to_string(line)));
  }
  if (bytes_ > kMaxPageBytes) {
    throw std::runtime_error(too_large(path_ + ": the page would exceed " + std::to_string(kMaxPageBytes >> 20) + " MB by line " + std::to_string(line)));
  }
}

CLI::App* add_view_command(CLI::App& app, ViewOptions& o) {
  auto* cmd = app.add_subcommand("view", "write a self-contained HTML page that replays a recording (--trajectories) in 3D (docs/viewer.md)");
  cmd->add_option("recording", o.recording, "a file written by --trajectories, or a MAPF result file (run --result)")->required()->check(CLI::ExistingFile);
  cmd->add_option("-o,--out", o.out, "the page to write (HTML)")->required();
  cmd->add_option("--every", o.every, "keep every K-th tick")->check(CLI::Range(1u, 1000000u))->capture_default_str();
  cmd->add_option("--region", o.region, "keep the cells from x0,y0,z0 to x1,y1,z1 (inclusive)")->delimiter(',')->expected(6);
  cmd->add_option("--map", o.map, "a result file's map (default: its map_file=, beside it)")->check(CLI::ExistingFile);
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

  const PageData d = is_mapf_result(o.recording) ? mapf_page_data(o, three_js.size() + controls_js.size() + kViewerPage.size())
                                                  : recording_page_data(o, three_js.size() + controls_js.size() + kViewerPage.size());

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

  page << "{\"name\":" << nlohmann::json(d.name).dump() << ",\"seed\":" << (d.seed < 0 ? std::string("null") : std::to_string(d.seed)) << ",\"version\":" << d.version << ",\"zone\":[" << d.zone[0] << ','
       << d.zone[1] << ',' << d.zone[2] << "],\"drones\":" << d.drones << ",\"statics\":[" << d.statics << "],\"destinations\":[" << d.destinations << ']';
  const auto list = [&](const char* key, const std::vector<std::string>& rows, bool arrays, bool quoted) {
    page << ",\"" << key << "\":[";
    for (std::size_t i = 0; i < rows.size(); ++i) {
      page << (i ? "," : "") << (arrays ? "[" : quoted ? "\"" : "") << rows[i] << (arrays ? "]" : quoted ? "\"" : "");
    }
    page << ']';
  };
  list("ticks", d.ticks, false, false);
  list("pos", d.pos, true, false);
  list("states", d.states, false, true);
  if (d.has_held) {
    list("held", d.held, true, false);
  } else {
    page << ",\"held\":null";
  }
  list("birds", d.birds, true, false);
  page << ",\"events\":[";
  for (std::size_t i = 0; i < d.events.size(); ++i) {
    const PageEvent& e = d.events[i];
    page << (i ? "," : "") << '[' << e.tick << ',' << (e.collision ? 1 : 0) << ',' << e.x << ',' << e.y << ',' << e.z << ',' << nlohmann::json(e.what).dump() << ']';
  }
  page << "]}";
  page << tmpl.substr(data_at + std::string_view("/*RECORDING_DATA*/").size());
  page.close();
  if (!page) throw std::runtime_error(o.out + ": cannot write");
  outputs.commit();
  std::printf("wrote %s: %zu ticks of %zu drones, %zu events\n", o.out.c_str(), d.ticks.size(), d.drones, d.events.size());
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
