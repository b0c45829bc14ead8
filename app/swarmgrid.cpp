// swarmgrid: the command line.
//
//   swarmgrid experiment paper [--approaches LIST|all] [--seed S] [--seeds N] [--mode M] [--threads T] [--out DIR]
//   swarmgrid run (--scenario FILE | --experiment N | --map F.map --scen F.scen --agents N [--height H]
//                 [--known-map] [--result FILE]) [--approach A] [--seed S] [--seeds N] [--mode M]
//                 [--threads T] [--out DIR] [--trajectories FILE] [--no-sensing] [--no-hazards] [--no-locks] [--no-evade]
//   (both: [--fail-on-collision proposed|any|none] and the approaches' own parameters, such as
//    --pso-iterations: `swarmgrid approaches` lists them)
//   swarmgrid validate FILE [--map F.map]   a recording (--trajectories) or a MAPF result file (--result)
//   swarmgrid approaches                  the approaches of the registry, their summaries and parameters
//   swarmgrid scale [--drones LIST] [--threads LIST] [--ticks N] ...   the throughput scaling run (scale_command.hpp)
//   swarmgrid view RECORDING -o PAGE.html [--every K] [--region x0,y0,z0,x1,y1,z1]   a 3D replay page (view_command.hpp)
//
// Outputs are written to temporary files and renamed into place only when the whole command succeeded,
// so that a failed run leaves no partial output behind.

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <unistd.h>

#include "fault_option.hpp"
#include "mapf_options.hpp"
#include "outputs.hpp"
#include "scale_command.hpp"
#include "view_command.hpp"
#include "swarmgrid/approaches/registry.hpp"
#include "swarmgrid/runtime/metrics.hpp"
#include "swarmgrid/runtime/recording.hpp"
#include "swarmgrid/runtime/run_config.hpp"
#include "swarmgrid/runtime/scenario.hpp"
#include "swarmgrid/runtime/validate.hpp"
#include "swarmgrid/version.hpp"

#ifndef SWARMGRID_GIT_DESCRIBE
#define SWARMGRID_GIT_DESCRIBE "unknown"
#endif

namespace {

using namespace swarmgrid::runtime;
using swarmgrid::approaches::Parameter;
using swarmgrid::approaches::Registry;
using swarmgrid::app::Outputs;
namespace fs = std::filesystem;

struct Common {
  std::uint64_t seed = 1;
  unsigned seeds = 1;
  std::string mode = "deterministic";
  unsigned threads = 2;
  std::string out;
  bool real_time = false;
  std::string fail_on = "proposed";
  std::uint64_t max_memory_mib = kDefaultMaxMemory >> 20;
  std::string faults;
  std::vector<std::uint32_t> move_every;
};

void add_common(CLI::App* cmd, Common& c, unsigned default_seeds, Registry& registry) {
  c.seeds = default_seeds;
  cmd->add_option("--seed", c.seed, "first seed; the runs use seeds S .. S+N-1")->capture_default_str();
  cmd->add_option("--seeds", c.seeds, "number of seeds N")->check(CLI::Range(1u, 100000u))->capture_default_str();
  cmd->add_option("--mode", c.mode,
                  "deterministic: the result of one actor at a time by priority hash(seed, tick, drone) (same seed, "
                  "same result, whatever the threads and tiles); concurrent: actors race on the lock table")
      ->check(CLI::IsMember({"deterministic", "concurrent"}))
      ->capture_default_str();
  cmd->add_option("--threads", c.threads, "workers of the task arena, for the tiles of a large zone (runtime/tiles.hpp)")
      ->check(CLI::Range(1u, 1024u))
      ->capture_default_str();
  cmd->add_option("--max-memory", c.max_memory_mib, "refuse a scenario whose run would need more than this many MiB (the estimate of docs/scenario.md)")
      ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{1} << 30))
      ->capture_default_str();
  swarmgrid::app::add_fault_option(cmd, c.faults);
  cmd->add_option("--move-every", c.move_every,
                  "heterogeneous speeds: comma list of move periods in ticks; each drone moves every K ticks, K drawn from the list "
                  "by hash(seed, drone) (overrides the scenario's drones[].move_every)")
      ->delimiter(',')
      ->check(CLI::Range(1u, kMaxMoveEvery));
  cmd->add_flag("--real-time", c.real_time, "pace the ticks on the wall clock (50 ms each) instead of back to back");
  cmd->add_option("--fail-on-collision", c.fail_on,
                  "exit 3 if a run of `proposed` or `guided` collides (default), if any run does, or never (a lock violation always does): the baselines' "
                  "collisions are what the comparison measures")
      ->check(CLI::IsMember({"proposed", "any", "none"}))
      ->capture_default_str();
  // Each approach's own parameters, bound to the registry's objects (both subcommands bind the same ones;
  // only one runs).
  for (const auto& approach : registry.all()) {
    for (const Parameter& p : approach->parameters()) {
      if (p.flag.empty()) continue;
      cmd->add_option("--" + p.flag, *p.value, p.help)->check(CLI::Range(p.min, p.max))->capture_default_str();
    }
  }
}

RunConfig config_of(const Common& c) {
  RunConfig r;
  r.mode = c.mode == "concurrent" ? RunMode::concurrent : RunMode::deterministic;
  r.threads = c.threads;
  r.real_time = c.real_time;
  r.faults = FaultPlan::parse(c.faults);  // checked by --fault's validator
  return r;
}

struct Row {
  std::string experiment;
  RunMetrics m;
};

std::string csv_header() {
  // own_*: what only the approach knows of its drones (metrics.hpp: ABC and CAT); the rest the loop observes.
  return "approach,experiment,seed,mode,threads,arl,llr,nc,t_ms,completion,lb_arl,lb_llr,u2uc,soc,moc,ahc,own_abc,"
         "own_cat_ticks,own_cat_ms,u2ud,sod,mod,makespan,ticks,lock_violations,events,matches,unplanned,replans,"
         "refused,late,early_dropped,out_of_range,duplicates,faults,injected,failed,completion_alive,overruns,soc_known,drones,arrived,unknown_names";
}

std::string csv_row(const Row& r) {
  const RunMetrics& m = r.m;
  std::ostringstream s;
  s << std::setprecision(10) << m.approach << ',' << r.experiment << ',' << m.seed << ',' << to_string(m.mode) << ','
    << m.threads << ',' << m.arl << ',' << m.llr << ',' << m.nc << ',' << m.t_ms << ',' << m.completion << ','
    << m.lb_arl << ',' << m.lb_llr << ',' << m.u2uc << ',' << m.soc << ',' << m.moc << ',' << m.ahc << ',' << m.abc
    << ',' << m.cat_ticks << ',' << m.cat_ms << ',' << m.u2ud << ',' << m.sod << ',' << m.mod << ',' << m.makespan << ','
    << m.ticks << ',' << m.lock_violations << ',' << m.events << ',' << m.matches << ',' << m.unplanned << ','
    << m.replans << ',' << m.refused << ',' << m.late << ',' << m.early_dropped << ',' << m.out_of_range << ','
    << m.duplicates << ',' << (m.faults.empty() ? "none" : '"' + m.faults + '"') << ',' << m.injected.total() << ','
    << m.failed << ',' << m.completion_alive << ',' << m.overruns.size() << ',' << m.soc_known << ',' << m.drones << ',' << m.arrived << ',' << m.unknown_names;
  return s.str();
}

// The plan and how many times each fault struck.
nlohmann::json faults_json(const RunMetrics& m) {
  nlohmann::json injected = nlohmann::json::object();
  for (std::size_t k = 0; k < kFaultKinds; ++k) injected[std::string(fault_name(static_cast<Fault>(k)))] = m.injected.injected[k];
  return {{"plan", m.faults}, {"injected", injected}};
}

nlohmann::json json_of(const Row& r, const Scenario& s, const RunConfig& c, const Registry& registry) {
  nlohmann::json own = nlohmann::json::object();  // the approach's own parameters
  for (const Parameter& p : registry.find(r.m.approach).parameters()) own[p.key] = *p.value;
  const RunMetrics& m = r.m;
  return {{"approach", m.approach},
          {"experiment", r.experiment},
          {"scenario", m.scenario},
          {"seed", m.seed},
          {"mode", to_string(m.mode)},
          {"threads", m.threads},
          {"version", swarmgrid::version()}, {"commit", SWARMGRID_GIT_DESCRIBE},
          {"parameters",
           {{"zone", {s.x, s.y, s.z}},
            {"drones", s.starts.size()},
            {"static_obstacles", s.static_obstacles.size()},
            {"moving_obstacles", s.birds.count},
            {"move_every", s.birds.move_every},
            {"sensing_range", s.sensing_range},
            {"tick_ms", s.tick_ms},
            {"max_ticks", s.max_ticks},
            {"hover_patience", s.navigation.hover_patience},
            {"wander_limit", s.navigation.wander_limit},
            {"backtrack_steps", s.navigation.backtrack_steps},
            {"backtrack_attempts", s.navigation.backtrack_attempts},
            {"sensing", c.sensing},
            {"hazards", c.hazards},
            {"locks", c.locks},
            {"evade", c.evade},
            {"rereport", c.rereport},
            {r.m.approach, own}}},
          {"metrics",
           {{"arl", m.arl}, {"llr", m.llr}, {"nc", m.nc}, {"t_ms", m.t_ms}, {"completion", m.completion},
            {"lb_arl", m.lb_arl}, {"lb_llr", m.lb_llr}, {"u2uc", m.u2uc}, {"soc", m.soc}, {"moc", m.moc},
            {"ahc", m.ahc}, {"own_abc", m.abc}, {"own_cat_ticks", m.cat_ticks}, {"own_cat_ms", m.cat_ms}, {"u2ud", m.u2ud},
            {"sod", m.sod}, {"mod", m.mod}, {"makespan", m.makespan}, {"ticks", m.ticks},
            {"lock_violations", m.lock_violations}, {"events", m.events}, {"matches", m.matches},
            {"unplanned", m.unplanned}, {"replans", m.replans}, {"refused", m.refused}, {"late", m.late},
            {"early_dropped", m.early_dropped}, {"out_of_range", m.out_of_range}, {"duplicates", m.duplicates}, {"unknown_names", m.unknown_names},
            {"failed", m.failed}, {"completion_alive", m.completion_alive}, {"overrun_ticks", m.overruns},
            {"soc_known", m.soc_known}}},
          {"faults", faults_json(m)}};
}

struct Stat {
  double mean = 0, sd = 0;
};
template <class F>
Stat stat(const std::vector<const Row*>& rows, F f) {
  Stat s;
  for (const Row* r : rows) s.mean += f(r->m);
  s.mean /= static_cast<double>(rows.size());
  for (const Row* r : rows) s.sd += (f(r->m) - s.mean) * (f(r->m) - s.mean);
  s.sd = rows.size() > 1 ? std::sqrt(s.sd / static_cast<double>(rows.size() - 1)) : 0;
  return s;
}

void print_table(const std::vector<Row>& rows) {
  std::map<std::pair<std::string, std::string>, std::vector<const Row*>> groups;
  for (const Row& r : rows) groups[{r.m.approach, r.experiment}].push_back(&r);
  std::printf("\n%-10s %-12s %5s  %-13s %-13s %-9s %-13s %-11s %-8s %-8s %-9s %-9s %-9s\n", "approach", "experiment", "seeds",
              "ARL", "LLR", "NC", "T (ms)", "completion", "LB ARL", "LB LLR", "AHC", "ABC*", "CAT* (ms)");
  for (const auto& [key, g] : groups) {
    auto pm = [](Stat s, int prec) {
      std::ostringstream o;
      o << std::fixed << std::setprecision(prec) << s.mean << " ±" << s.sd;
      return o.str();
    };
    const Stat arl = stat(g, [](const RunMetrics& m) { return m.arl; });
    const Stat llr = stat(g, [](const RunMetrics& m) { return static_cast<double>(m.llr); });
    const Stat t = stat(g, [](const RunMetrics& m) { return m.t_ms; });
    const Stat comp = stat(g, [](const RunMetrics& m) { return m.completion; });
    double nc = 0;
    for (const Row* r : g) nc += static_cast<double>(r->m.nc);
    std::printf("%-10s %-12s %5zu  %-13s %-13s %-9.0f %-13s %-11s %-8.1f %-8.1f %-9.2f %-9.2f %-9.0f\n", key.first.c_str(),
                key.second.c_str(), g.size(), pm(arl, 1).c_str(), pm(llr, 1).c_str(), nc, pm(t, 2).c_str(),
                pm(comp, 3).c_str(), stat(g, [](const RunMetrics& m) { return m.lb_arl; }).mean,
                stat(g, [](const RunMetrics& m) { return static_cast<double>(m.lb_llr); }).mean,
                stat(g, [](const RunMetrics& m) { return m.ahc; }).mean, stat(g, [](const RunMetrics& m) { return m.abc; }).mean,
                stat(g, [](const RunMetrics& m) { return m.cat_ms; }).mean);
  }
  std::printf("(NC is the total over the seeds; the other columns are means ± standard deviations over the seeds. ABC* and\n"
              " CAT*: the approach's own count of its drones; the others are the tick loop's, the same for every approach.)\n");
}

// `swarmgrid approaches`: each approach's name, summary, and parameters with their defaults.
void print_approaches(const Registry& registry) {
  for (const auto& a : registry.all()) {
    std::printf("%-10s %s\n", std::string(a->name()).c_str(), std::string(a->summary()).c_str());
    for (const Parameter& p : a->parameters()) {
      if (p.flag.empty()) continue;
      std::printf("%-10s   --%s %u  (%s)\n", "", p.flag.c_str(), *p.value, p.help.c_str());
    }
  }
}

int run_all(const std::vector<std::pair<std::string, std::function<Scenario(std::uint64_t)>>>& experiments, const Common& c,
            RunConfig config, const std::string& trajectories, const std::vector<std::string>& approaches, const Registry& registry,
            const swarmgrid::app::MapfOptions* mapf = nullptr) {
  std::vector<Row> rows;
  nlohmann::json runs = nlohmann::json::array();
  Outputs outputs(c.out);
  // A MAPF result file (--result): one run, written under a temporary name and renamed with the rest.
  const bool result = mapf != nullptr && !mapf->result.empty();
  Outputs result_output(result ? fs::path(mapf->result).parent_path().string() : std::string());
  if (result && approaches.size() * experiments.size() * c.seeds != 1) throw std::invalid_argument("--result writes one run: use --seeds 1");
  if (c.seed > std::numeric_limits<std::uint64_t>::max() - (c.seeds - 1)) {
    throw std::invalid_argument("--seed " + std::to_string(c.seed) + " with --seeds " + std::to_string(c.seeds) + ": the last seed would exceed 2^64 - 1");
  }
  std::ofstream traj;
  fs::path traj_tmp;
  struct RemoveUnlessRenamed {  // a failed run leaves no partial recording behind
    fs::path* path;
    ~RemoveUnlessRenamed() {
      std::error_code ec;
      if (!path->empty()) fs::remove(*path, ec);
    }
  } traj_guard{&traj_tmp};
  if (!trajectories.empty()) {
    traj_tmp = fs::path(trajectories).parent_path() / ("." + fs::path(trajectories).filename().string() + ".partial");
    if (!traj_tmp.parent_path().empty()) fs::create_directories(traj_tmp.parent_path());
    traj.open(traj_tmp);
    if (!traj) throw std::runtime_error(trajectories + ": cannot write");
  }
  const bool tty = isatty(fileno(stderr));
  const std::size_t total = approaches.size() * experiments.size() * c.seeds;
  std::size_t done = 0;
  for (const std::string& approach : approaches) {
  for (const auto& [name, make] : experiments) {
    for (std::uint64_t seed = c.seed; seed < c.seed + c.seeds; ++seed) {
      Scenario s = make(seed);
      if (!c.move_every.empty()) assign_move_every(s, c.move_every);
      validate(s, s.name, c.max_memory_mib << 20);
      if (traj.is_open()) {
        write_recording_header(traj, s, name);
        config.trajectories = &traj;
      }
      std::optional<swarmgrid::app::MapfRecorder> recorder;
      RunConfig run_config = config;
      if (result) {
        recorder.emplace(s, *mapf, approach);
        recorder->attach(run_config);
      }
      Row row{name, swarmgrid::approaches::run(registry.find(approach), s, run_config)};
      if (recorder) {
        auto out = result_output.open(fs::path(mapf->result).filename().string());
        recorder->write(out, row.m.t_ms);
        out.close();
        if (!out) throw std::runtime_error(mapf->result + ": cannot write");
      }
      runs.push_back(json_of(row, s, config, registry));
      rows.push_back(std::move(row));
      ++done;
      std::fprintf(stderr, tty ? "\r[%zu/%zu] %s, experiment %s, seed %llu: NC %llu, completion %.2f   "
                               : "[%zu/%zu] %s, experiment %s, seed %llu: NC %llu, completion %.2f\n",
                   done, total, approach.c_str(), name.c_str(), static_cast<unsigned long long>(seed),
                   static_cast<unsigned long long>(rows.back().m.nc), rows.back().m.completion);
    }
  }
  }
  if (tty) std::fprintf(stderr, "\n");
  print_table(rows);
  if (!c.out.empty()) {
    auto csv = outputs.open("runs.csv");
    csv << csv_header() << '\n';
    for (const Row& r : rows) csv << csv_row(r) << '\n';
    auto json = outputs.open("runs.json");
    json << nlohmann::json{{"version", swarmgrid::version()}, {"commit", SWARMGRID_GIT_DESCRIBE}, {"runs", runs}}.dump(2) << '\n';
    csv.close();
    json.close();
    outputs.commit();
    std::printf("wrote %s/runs.csv and %s/runs.json\n", c.out.c_str(), c.out.c_str());
  }
  if (result) {
    result_output.commit();
    std::printf("wrote %s\n", mapf->result.c_str());
  }
  if (traj.is_open()) {
    traj.close();
    fs::rename(traj_tmp, trajectories);
    traj_tmp.clear();
  }
  std::uint64_t nc = 0;
  for (const Row& r : rows) {
    const bool ours = r.m.approach == "proposed" || r.m.approach == "guided";
    if (c.fail_on == "any" || (c.fail_on == "proposed" && ours)) nc += r.m.nc;
    nc += r.m.lock_violations;  // a broken lock invariant fails the command whatever --fail-on-collision says
  }
  return nc == 0 ? 0 : 3;  // collisions of the system under test fail the command, reported, never hidden
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"swarmgrid: online, collision-free path generation and navigation for swarms of UAVs"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("swarmgrid ") + swarmgrid::version() + " (" + SWARMGRID_GIT_DESCRIBE + ")");
  Registry registry;  // every approach and its parameters (approaches/registry.hpp)
  const std::vector<std::string> names = registry.names();
  std::string listed;
  for (const std::string& n : names) listed += (listed.empty() ? "" : ", ") + n;

  auto* experiment = app.add_subcommand("experiment", "run a set of experiments and print a table shaped like the paper's Table 4");
  std::string which;
  experiment->add_option("name", which, "the set: `paper` (the paper's four experiments, Table 3)")
      ->required()
      ->check(CLI::IsMember({"paper"}));
  Common exp_common;
  add_common(experiment, exp_common, 10, registry);
  exp_common.out = "out/paper";
  experiment->add_option("--out", exp_common.out, "directory for runs.csv and runs.json")->capture_default_str();
  std::vector<std::string> approaches{"proposed"};
  std::vector<std::string> names_or_all = names;
  names_or_all.emplace_back("all");
  experiment
      ->add_option("--approaches", approaches,
                   "comma list of approaches, as named in runs.csv (" + listed + "; `swarmgrid approaches` says what each is); "
                   "`all` for every one")
      ->delimiter(',')
      ->check(CLI::IsMember(names_or_all))
      ->capture_default_str();

  auto* run = app.add_subcommand("run", "run one scenario file or one of the paper's experiments");
  std::string scenario_file;
  int experiment_no = 0;
  auto* scen_opt = run->add_option("--scenario", scenario_file, "scenario file (JSON, docs/scenario.md)")->check(CLI::ExistingFile);
  auto* exp_opt = run->add_option("--experiment", experiment_no, "one of the paper's experiments, 1 to 4")->check(CLI::Range(1, 4));
  scen_opt->excludes(exp_opt);
  swarmgrid::app::MapfOptions mapf;
  swarmgrid::app::add_mapf_options(run, mapf, {scen_opt, exp_opt});
  Common run_common;
  add_common(run, run_common, 1, registry);
  run->add_option("--out", run_common.out, "directory for runs.csv and runs.json (none: print only)");
  std::string trajectories;
  run->add_option("--trajectories", trajectories, "record every entity's position per tick (JSON lines) to FILE");
  std::string run_approach_name = "proposed";
  run->add_option("--approach", run_approach_name, "one of " + listed + " (`swarmgrid approaches`)")
      ->check(CLI::IsMember(names))
      ->capture_default_str();
  bool no_sensing = false, no_hazards = false, no_locks = false, no_evade = false, no_rereport = false;
  run->add_flag("--no-sensing", no_sensing, "ablation: no obstacle is ever reported to the CEP stage");
  run->add_flag("--no-hazards", no_hazards, "ablation: the actors ignore the CEP predictions");
  run->add_flag("--no-locks", no_locks, "ablation: the actors move without the lock table");
  run->add_flag("--no-rereport", no_rereport, "ablation: a sensed static obstacle is reported once, not again until it is known (docs/reliability.md)");
  run->add_flag("--no-evade", no_evade, "ablation: the actors do not evade approaching birds (an addition to the paper's method)");

  auto* validate_cmd = app.add_subcommand("validate", "re-check a recorded trajectory for collisions and illegal moves");
  std::string recording;
  validate_cmd->add_option("file", recording, "a file written by --trajectories, or a MAPF result file (--result)")->required()->check(CLI::ExistingFile);
  std::string result_map;
  validate_cmd->add_option("--map", result_map, "a MAPF result's map (default: its map_file=, beside the result)")->check(CLI::ExistingFile);

  auto* approaches_cmd = app.add_subcommand("approaches", "list the approaches: name (as in runs.csv), what each is, its parameters");

  swarmgrid::app::ScaleOptions scale_options;
  auto* scale_cmd = swarmgrid::app::add_scale_command(app, scale_options);
  swarmgrid::app::ViewOptions view_options;
  auto* view_cmd = swarmgrid::app::add_view_command(app, view_options);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; a bad flag or value exits 2 like every other bad input, with CLI11's
    // message naming the option.
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    if (*experiment) {
      std::vector<std::pair<std::string, std::function<Scenario(std::uint64_t)>>> set;
      for (int e = 1; e <= 4; ++e) set.emplace_back(std::to_string(e), [e](std::uint64_t seed) { return paper_experiment(e, seed); });
      if (std::find(approaches.begin(), approaches.end(), "all") != approaches.end()) approaches = names;
      return run_all(set, exp_common, config_of(exp_common), "", approaches, registry);
    }
    if (*run) {
      if (scenario_file.empty() && experiment_no == 0 && !swarmgrid::app::mapf_asked(mapf)) {
        throw CLI::RequiredError("--scenario, --experiment or --map");
      }
      RunConfig config = config_of(run_common);
      config.sensing = !no_sensing;
      config.hazards = !no_hazards;
      config.locks = !no_locks;
      config.evade = !no_evade;
      config.rereport = !no_rereport;
      std::vector<std::pair<std::string, std::function<Scenario(std::uint64_t)>>> set;
      if (swarmgrid::app::mapf_asked(mapf)) {
        const Scenario base = swarmgrid::app::mapf_scenario(mapf);
        set.emplace_back(base.name, [base](std::uint64_t seed) {
          Scenario s = base;
          s.seed = seed;
          return s;
        });
      } else if (!scenario_file.empty()) {
        const Scenario base = load_scenario(scenario_file, run_common.max_memory_mib << 20);
        const bool seeded = run_common.seeds > 1 || run->count("--seed") > 0;
        set.emplace_back(base.name, [base, seeded](std::uint64_t seed) {
          Scenario s = base;
          if (seeded) s.seed = seed;
          return s;
        });
      } else {
        set.emplace_back(std::to_string(experiment_no), [experiment_no](std::uint64_t seed) { return paper_experiment(experiment_no, seed); });
      }
      return run_all(set, run_common, config, trajectories, {run_approach_name}, registry, &mapf);
    }
    if (*scale_cmd) return swarmgrid::app::run_scale(scale_options, registry);
    if (*view_cmd) return swarmgrid::app::run_view(view_options);
    if (*approaches_cmd) {
      print_approaches(registry);
      return 0;
    }
    std::ifstream in(recording);
    if (!in) throw std::runtime_error(recording + ": cannot read the recording");
    if (in.peek() == 'a') {  // "agents=": a MAPF result file
      return validate_mapf_result(in, recording, result_map, std::cout) == 0 ? 0 : 4;
    }
    const RecordingCheck check = validate_recording(in, recording, std::cout);
    return check.problems == 0 ? 0 : 4;
  } catch (const CLI::Error& e) {
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "swarmgrid: error: %s\n", e.what());
    return 2;
  }
}
