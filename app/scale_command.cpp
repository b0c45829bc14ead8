// `swarmgrid scale` (scale_command.hpp): the cases, their child processes, the table and the outputs.
#include "scale_command.hpp"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "fault_option.hpp"
#include "outputs.hpp"
#include "scale_case.hpp"
#include "swarmgrid/cep/stage.hpp"
#include "swarmgrid/version.hpp"

#ifndef SWARMGRID_GIT_DESCRIBE
#define SWARMGRID_GIT_DESCRIBE "unknown"
#endif

namespace swarmgrid::app {

namespace {

// The first line of `path` that starts with `key`, after the colon (/proc/cpuinfo's "model name").
std::string proc_field(const std::string& path, const std::string& key) {
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(key, 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) return line.substr(line.find_first_not_of(" \t", colon + 1));
    }
  }
  return "unknown";
}

// Transparent huge pages: the bracketed choice of /sys/kernel/mm/transparent_hugepage/enabled.
std::string huge_pages() {
  std::ifstream in("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto a = all.find('['), b = all.find(']');
  return a != std::string::npos && b != std::string::npos && b > a ? all.substr(a + 1, b - a - 1) : "unknown";
}

// The scan kernel the stage runs on this CPU (`best` resolved).
std::string scan_kernel() {
  cep::StageConfig config;
  config.zone = {1, 1, 1, 0, 0, 0};
  config.queue_capacity = 16;
  return std::string(cep::to_string(cep::CepStage(config).scan_kernel()));
}

struct Child {
  nlohmann::json result;
  std::uint64_t peak_rss_bytes = 0;
};

// Runs `work` in a child process and returns what it printed (one JSON object) and its peak RSS. The
// parent has started no threads (the cases are run only in children), so fork() is safe. A failed child's
// error is rethrown here, naming `what`.
template <class Work>
Child in_child(const std::string& what, Work work) {
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error("scale: pipe: " + std::string(std::strerror(errno)));
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("scale: fork: " + std::string(std::strerror(errno)));
  if (pid == 0) {
    close(fds[0]);
    int code = 0;
    std::string out;
    try {
      out = work().dump();
    } catch (const std::exception& e) {
      out = nlohmann::json{{"error", e.what()}}.dump();
      code = 2;
    }
    for (std::size_t done = 0; done < out.size();) {
      const ssize_t n = write(fds[1], out.data() + done, out.size() - done);
      if (n <= 0) _exit(2);
      done += static_cast<std::size_t>(n);
    }
    _exit(code);  // no destructors, no atexit: the child's state dies with it
  }
  close(fds[1]);
  std::string text;
  char buffer[4096];
  for (ssize_t n; (n = read(fds[0], buffer, sizeof buffer)) != 0;) {
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) break;
    text.append(buffer, static_cast<std::size_t>(n));
  }
  close(fds[0]);
  int status = 0;
  rusage usage{};
  while (wait4(pid, &status, 0, &usage) < 0 && errno == EINTR) {
  }
  if (WIFSIGNALED(status)) throw std::runtime_error(what + ": killed by signal " + std::to_string(WTERMSIG(status)));
  Child c;
  try {
    c.result = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception&) {
    throw std::runtime_error(what + ": exited " + std::to_string(WEXITSTATUS(status)) + " without a result");
  }
  if (c.result.contains("error")) throw std::runtime_error(what + ": " + c.result["error"].get<std::string>());
  c.peak_rss_bytes = static_cast<std::uint64_t>(usage.ru_maxrss) * 1024u;  // ru_maxrss is in KiB on Linux
  return c;
}

std::string fixed(double v, int precision) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(precision);
  s << v;
  return s.str();
}

}  // namespace

CLI::App* add_scale_command(CLI::App& app, ScaleOptions& o) {
  auto* cmd = app.add_subcommand("scale", "throughput scaling run: drone-ticks/s, per-phase ns, peak RSS, per drone count and thread count");
  cmd->add_option("--drones", o.drones, "comma list of swarm sizes (the scale workload, docs/scaling.md)")
      ->delimiter(',')
      ->check(CLI::Range(std::size_t{1}, std::size_t{20000000}))
      ->capture_default_str();
  cmd->add_option("--threads", o.threads, "comma list of worker counts")->delimiter(',')->check(CLI::Range(1u, 1024u))->capture_default_str();
  cmd->add_option("--ticks", o.ticks, "measured ticks per case")->check(CLI::Range(1u, 1000000u))->capture_default_str();
  cmd->add_option("--warmup", o.warmup, "ticks run first and not measured (the windows fill)")->check(CLI::Range(0u, 1000000u))->capture_default_str();
  cmd->add_option("--seed", o.seed, "the workload's and the run's seed")->capture_default_str();
  cmd->add_option("--mode", o.mode, "concurrent (actors race on the lock table) or deterministic")
      ->check(CLI::IsMember({"concurrent", "deterministic"}))
      ->capture_default_str();
  auto* scenario = cmd->add_option("--scenario", o.scenario, "fly this scenario file (lifelong) in place of the generated workload")
                       ->check(CLI::ExistingFile);
  cmd->get_option("--drones")->excludes(scenario);
  cmd->add_flag("--phases", o.phases_only, "print the per-phase table only");
  add_fault_option(cmd, o.faults);
  cmd->add_option("--max-memory", o.max_memory_mib, "refuse a case whose run would need more than this many MiB (the estimate of docs/scenario.md)")
      ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{1} << 30))
      ->capture_default_str();
  cmd->add_option("--out", o.out, "directory for scale.csv and scale.json")->capture_default_str();
  cmd->add_option("--cas-ops", o.cas_ops, "acquire/release pairs per worker of the raw CAS measurement")
      ->check(CLI::Range(std::uint64_t{1000}, std::uint64_t{1000000000}))
      ->capture_default_str();
  return cmd;
}

int run_scale(const ScaleOptions& o, const approaches::Registry& registry) {
  const bool tty = isatty(fileno(stderr));
  const std::vector<std::size_t> sizes = o.scenario.empty() ? o.drones : std::vector<std::size_t>{0};
  const std::string cpu = proc_field("/proc/cpuinfo", "model name");
  const std::string kernel = scan_kernel();
  const std::string thp = huge_pages();
  std::vector<nlohmann::json> cases;
  const std::size_t total = sizes.size() * o.threads.size();
  for (const std::size_t drones : sizes) {
    for (const unsigned threads : o.threads) {
      ScaleCase c;
      c.drones = drones;
      c.scenario_file = o.scenario;
      c.threads = threads;
      c.mode = o.mode == "deterministic" ? runtime::RunMode::deterministic : runtime::RunMode::concurrent;
      c.ticks = o.ticks;
      c.warmup = o.warmup;
      c.seed = o.seed;
      c.faults = runtime::FaultPlan::parse(o.faults);  // checked by --fault's validator
      c.max_memory = o.max_memory_mib << 20;
      const std::string what = (o.scenario.empty() ? std::to_string(drones) + " drones" : o.scenario) + ", " +
                               std::to_string(threads) + (threads == 1 ? " thread" : " threads");
      std::fprintf(stderr, tty ? "\r[%zu/%zu] %s: flying...          " : "[%zu/%zu] %s\n", cases.size() + 1, total, what.c_str());
      Child run = in_child(what, [&] { return measure_run(c, registry); });
      const Child cas = in_child(what + " (raw CAS)", [&] { return measure_cas(c, o.cas_ops); });
      nlohmann::json j = run.result;
      const double drones_flown = j["drones"].get<double>();
      j["peak_rss_bytes"] = run.peak_rss_bytes;
      j["bytes_per_drone"] = static_cast<double>(run.peak_rss_bytes) / drones_flown;
      j["bytes_per_cell"] = static_cast<double>(run.peak_rss_bytes) / j["cells"].get<double>();
      j["cas_pairs_per_s"] = cas.result["cas_pairs_per_s"];
      j["mode"] = o.mode;
      cases.push_back(std::move(j));
    }
  }
  if (tty) std::fprintf(stderr, "\r%60s\r", "");
  // Speedups against the one-thread case of the same size, run and raw CAS alike.
  std::map<std::uint64_t, const nlohmann::json*> one_thread;
  for (const nlohmann::json& j : cases) {
    if (j["threads"].get<unsigned>() == 1) one_thread[j["drones"].get<std::uint64_t>()] = &j;
  }
  for (nlohmann::json& j : cases) {
    const auto base = one_thread.find(j["drones"].get<std::uint64_t>());
    const bool has = base != one_thread.end() && (*base->second)["drone_ticks_per_s"].get<double>() > 0;
    j["speedup"] = has ? j["drone_ticks_per_s"].get<double>() / (*base->second)["drone_ticks_per_s"].get<double>() : 0.0;
    j["cas_speedup"] = has ? j["cas_pairs_per_s"].get<double>() / (*base->second)["cas_pairs_per_s"].get<double>() : 0.0;
  }
  if (!o.phases_only) {
    std::printf("%9s %7s %14s %13s %7s %12s %6s %11s %11s %7s %9s %8s %6s %5s %5s\n", "drones", "threads", "drone-ticks/s",
                "ns/drone-tick", "speedup", "CAS pairs/s", "CAS x", "events/s", "matches/s", "refused", "peak RSS", "B/drone",
                "B/cell", "NC", "locks");
    for (const nlohmann::json& j : cases) {
      std::printf("%9llu %7u %14.0f %13.0f %7.2f %12.3g %6.2f %11.3g %11.3g %7llu %7.0fMB %8.0f %6.1f %5llu %5llu\n",
                  j["drones"].get<unsigned long long>(), j["threads"].get<unsigned>(), j["drone_ticks_per_s"].get<double>(),
                  j["ns_per_drone_tick"]["total"].get<double>(), j["speedup"].get<double>(), j["cas_pairs_per_s"].get<double>(),
                  j["cas_speedup"].get<double>(), j["stage"]["events_per_s"].get<double>(), j["stage"]["matches_per_s"].get<double>(),
                  j["stage"]["refused"].get<unsigned long long>(), j["peak_rss_bytes"].get<double>() / 1e6,
                  j["bytes_per_drone"].get<double>(), j["bytes_per_cell"].get<double>(), j["nc"].get<unsigned long long>(),
                  j["lock_violations"].get<unsigned long long>());
    }
    std::printf("\n");
  }
  std::printf("ns per drone-tick, by phase\n%9s %7s %8s %8s %8s %8s %12s %8s %8s\n", "drones", "threads", "birds", "sensing", "cep", "sinks",
              "decide+move", "audit", "total");
  for (const nlohmann::json& j : cases) {
    const nlohmann::json& p = j["ns_per_drone_tick"];
    std::printf("%9llu %7u %8.0f %8.0f %8.0f %8.0f %12.0f %8.0f %8.0f\n", j["drones"].get<unsigned long long>(), j["threads"].get<unsigned>(),
                p["birds"].get<double>(), p["sensing"].get<double>(), p["cep"].get<double>(), p["sinks"].get<double>(),
                p["decide_move"].get<double>(), p["audit"].get<double>(), p["total"].get<double>());
  }
  Outputs outputs(o.out);
  {
    auto csv = outputs.open("scale.csv");
    csv << "version,cpu,scan_kernel,huge_pages,seed,mode,drones,threads,zone_side,cells,ticks,warmup,drone_ticks_per_s,"
           "ns_birds,ns_sensing,ns_cep,ns_sinks,ns_decide_move,ns_audit,ns_total,speedup,cas_pairs_per_s,cas_speedup,"
           "events_per_s,matches_per_s,refused,peak_rss_bytes,bytes_per_drone,bytes_per_cell,nc,u2uc,soc,moc,lock_violations,arrivals\n";
    for (const nlohmann::json& j : cases) {
      const nlohmann::json& p = j["ns_per_drone_tick"];
      csv << swarmgrid::version() << ",\"" << cpu << "\"," << kernel << ',' << thp << ',' << o.seed << ',' << o.mode << ','
          << j["drones"] << ',' << j["threads"] << ',' << j["zone"][0] << ',' << j["cells"] << ',' << j["ticks"] << ',' << j["warmup"]
          << ',' << fixed(j["drone_ticks_per_s"].get<double>(), 0) << ',' << fixed(p["birds"].get<double>(), 1) << ','
          << fixed(p["sensing"].get<double>(), 1) << ',' << fixed(p["cep"].get<double>(), 1) << ','
          << fixed(p["sinks"].get<double>(), 1) << ',' << fixed(p["decide_move"].get<double>(), 1) << ','
          << fixed(p["audit"].get<double>(), 1) << ',' << fixed(p["total"].get<double>(), 1) << ','
          << fixed(j["speedup"].get<double>(), 3) << ',' << fixed(j["cas_pairs_per_s"].get<double>(), 0) << ','
          << fixed(j["cas_speedup"].get<double>(), 3) << ',' << fixed(j["stage"]["events_per_s"].get<double>(), 0) << ','
          << fixed(j["stage"]["matches_per_s"].get<double>(), 0) << ',' << j["stage"]["refused"] << ',' << j["peak_rss_bytes"]
          << ',' << fixed(j["bytes_per_drone"].get<double>(), 1) << ',' << fixed(j["bytes_per_cell"].get<double>(), 2) << ','
          << j["nc"] << ',' << j["u2uc"] << ',' << j["soc"] << ',' << j["moc"] << ',' << j["lock_violations"] << ','
          << j["arrivals"] << '\n';
    }
    auto json = outputs.open("scale.json");
    json << nlohmann::json{{"version", swarmgrid::version()}, {"commit", SWARMGRID_GIT_DESCRIBE}, {"cpu", cpu},       {"scan_kernel", kernel}, {"huge_pages", thp},
                           {"seed", o.seed},           {"mode", o.mode},   {"threads", o.threads},  {"cases", cases}}
                .dump(2)
         << '\n';
  }
  outputs.commit();
  std::printf("wrote %s/scale.csv and %s/scale.json (CPU %s, scan kernel %s, huge pages %s, seed %llu, %s)\n", o.out.c_str(),
              o.out.c_str(), cpu.c_str(), kernel.c_str(), thp.c_str(), static_cast<unsigned long long>(o.seed), o.mode.c_str());
  for (const nlohmann::json& j : cases) {
    if (j["lock_violations"].get<std::uint64_t>() > 0 || j["u2uc"].get<std::uint64_t>() > 0) return 3;
  }
  return 0;
}

}  // namespace swarmgrid::app
