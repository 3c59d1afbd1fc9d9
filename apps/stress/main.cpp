// cinechaser_stress: reliability figures of the closed-loop chase.
//   stress: cinechaser_stress --planner config/planner.ini --worlds 200 [--first-seed 1] [--dir D]
//   [--json F]
//     seeded random dense worlds, each with a random target route through random via-points;
//     reports collisions, occlusion-ratio, in-frame and visibility distributions, replan failures
//     and fallbacks, the worst replan time, and with [mapping] mode = online the map update and
//     the map update + replan cycle per scan (wall and thread CPU). Exit code 2 when any run
//     collided.
//   soak:   cinechaser_stress --planner config/planner.ini --soak 3600 [--first-seed 1] [--json F]
//     one chase of that many simulated seconds on a looping route; reports resident memory
//     over the run and the replan time at its start and end.
// Every world is written as a scenario file (chase_<seed>.ini) that the cinechaser app re-runs.
#include "RandomChase.h"

#include <cinechaser/simulation/Simulator.h>
#include <mrpt/3rdparty/tclap/CmdLine.h>
#include <mrpt/system/CTicTac.h>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

using namespace cinechaser;

namespace {

struct Distribution {
  double min = 0, p5 = 0, p25 = 0, median = 0, p75 = 0, p95 = 0, max = 0, mean = 0;
};

Distribution distribution(std::vector<double> v) {
  Distribution d;
  if (v.empty()) return d;
  std::sort(v.begin(), v.end());
  auto q = [&](double p) { return v[static_cast<std::size_t>(std::round(p * (v.size() - 1)))]; };
  d.min = v.front();
  d.p5 = q(0.05);
  d.p25 = q(0.25);
  d.median = q(0.5);
  d.p75 = q(0.75);
  d.p95 = q(0.95);
  d.max = v.back();
  for (double x : v) d.mean += x / v.size();
  return d;
}

std::string json(const TimingStats& t) {
  std::ostringstream os;
  os << "{\"median\": " << t.median << ", \"p95\": " << t.p95 << ", \"p99\": " << t.p99
     << ", \"max\": " << t.max << "}";
  return os.str();
}

std::string json(const Distribution& d) {
  std::ostringstream os;
  os << "{\"min\": " << d.min << ", \"p5\": " << d.p5 << ", \"p25\": " << d.p25
     << ", \"median\": " << d.median << ", \"p75\": " << d.p75 << ", \"p95\": " << d.p95
     << ", \"max\": " << d.max << ", \"mean\": " << d.mean << "}";
  return os.str();
}

void print(const char* name, const Distribution& d, const char* unit) {
  std::printf(
      "  %-26s min %.3f | p5 %.3f | p25 %.3f | median %.3f | p75 %.3f | p95 %.3f | max %.3f | mean "
      "%.3f %s\n",
      name, d.min, d.p5, d.p25, d.median, d.p75, d.p95, d.max, d.mean, unit);
}

/// [MB] resident set size of this process.
double residentMb() {
  std::ifstream f("/proc/self/statm");
  long pages = 0, resident = 0;
  f >> pages >> resident;
  return resident * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

/// [MB] heap held by a run record (vector capacities and strings).
double recordMb(const RunRecord& r) {
  double b = r.samples.capacity() * sizeof(RunSample) +
             r.observations.capacity() * sizeof(TimedPoint) +
             r.replans.capacity() * sizeof(ReplanRecord);
  for (const auto& p : r.replans)
    b += p.message.capacity() +
         (p.planned.capacity() + p.viewpoints.capacity() + p.predicted_target.capacity()) *
             sizeof(mrpt::math::TPoint3D);
  return b / (1024.0 * 1024.0);
}

int stress(int worlds, unsigned first_seed, const RandomChaseSpec& spec, const std::string& dir,
           const std::string& planner, const std::string& json_path) {
  std::vector<double> occlusion, in_frame, visibility, clearance, world_max_ms, all_ms;
  std::vector<double> update_ms, cycle_ms, cycle_cpu_ms;  // every scan of every world
  std::map<std::string, int> fallbacks, reasons;
  int collisions = 0, collided_worlds = 0, replans = 0, failures = 0, redraws = 0;
  double worst_ms = 0, sim_s = 0;
  unsigned worst_seed = 0;
  std::ostringstream per_world;
  mrpt::system::CTicTac wall;
  std::printf(
      "seed obst cover route_m dur_s | coll min_clear_m occl_ratio in_frame_%% mean_psi_m | "
      "replans "
      "fail fallbacks | max_ms | scans update_ms_med cycle_cpu_ms_med/p99\n");
  for (int w = 0; w < worlds; ++w) {
    const unsigned seed = first_seed + static_cast<unsigned>(w);
    const RandomChase rc = generateRandomChase(seed, spec, dir, planner);
    redraws += rc.attempts - 1;
    const RunRecord rec = simulate(rc.scenario);
    const RunMetrics m = computeMetrics(rec);
    int fb = 0;
    double max_ms = 0;
    for (const auto& r : rec.replans) {
      if (r.fallback != ReplanFallback::kNone) ++fallbacks[toString(r.fallback)], ++fb;
      if (!r.ok) ++reasons[toString(r.status)];
      if (r.total_ms > 0) all_ms.push_back(r.total_ms);
      max_ms = std::max(max_ms, r.total_ms);
    }
    if (max_ms > worst_ms) worst_ms = max_ms, worst_seed = seed;
    collisions += m.collisions;
    collided_worlds += m.collisions > 0;
    replans += m.replans;
    failures += m.replan_failures;
    sim_s += m.sim_duration_s;
    occlusion.push_back(m.occlusion_duration_s / m.sim_duration_s);
    in_frame.push_back(m.in_frame_fraction);
    for (const auto& sc : rec.scans) {
      update_ms.push_back(sc.update_ms);
      cycle_ms.push_back(sc.cycle_ms);
      cycle_cpu_ms.push_back(sc.cycle_cpu_ms);
    }
    visibility.push_back(m.mean_visibility_m);
    clearance.push_back(m.min_clearance_m);
    world_max_ms.push_back(max_ms);
    std::printf(
        "%4u %4d %5.2f %7.1f %5.1f | %4d %11.3f %10.3f %10.2f %10.3f | %7d %4d %9d | %6.1f | %5d "
        "%14.2f %8.2f/%.2f%s\n",
        seed, rc.obstacles, rc.footprint_fraction, rc.route_length, m.sim_duration_s, m.collisions,
        m.min_clearance_m, occlusion.back(), 100 * m.in_frame_fraction, m.mean_visibility_m,
        m.replans, m.replan_failures, fb, max_ms, m.map_scans, m.timing_map_update_ms.median,
        m.timing_map_cycle_cpu_ms.median, m.timing_map_cycle_cpu_ms.p99,
        m.collisions ? "  <-- COLLISION" : "");
    std::fflush(stdout);
    per_world << (w ? ",\n    " : "") << "{\"seed\": " << seed
              << ", \"collisions\": " << m.collisions
              << ", \"min_clearance_m\": " << m.min_clearance_m
              << ", \"occlusion_ratio\": " << occlusion.back()
              << ", \"in_frame_fraction\": " << m.in_frame_fraction
              << ", \"mean_visibility_m\": " << m.mean_visibility_m
              << ", \"replans\": " << m.replans << ", \"replan_failures\": " << m.replan_failures
              << ", \"fallbacks\": " << fb << ", \"max_replan_ms\": " << max_ms
              << ", \"map_scans\": " << m.map_scans
              << ", \"map_update_ms_median\": " << m.timing_map_update_ms.median
              << ", \"map_cycle_cpu_ms_median\": " << m.timing_map_cycle_cpu_ms.median
              << ", \"map_cycle_cpu_ms_p99\": " << m.timing_map_cycle_cpu_ms.p99 << "}";
  }
  const Distribution occ = distribution(occlusion), frame = distribution(in_frame),
                     vis = distribution(visibility), clr = distribution(clearance),
                     ms = distribution(all_ms);
  const TimingStats upd = timingStats(update_ms), cyc = timingStats(cycle_ms),
                    cyc_cpu = timingStats(cycle_cpu_ms);
  std::printf(
      "\n%d worlds (%d redrawn for lack of a route or a clear start), %.0f s simulated in %.0f s\n",
      worlds, redraws, sim_s, wall.Tac());
  std::printf("  collisions: %d (in %d worlds); lowest min clearance %.3f m\n", collisions,
              collided_worlds, clr.min);
  print("occlusion ratio", occ, "");
  print("in frame", frame, "");
  print("mean visibility psi", vis, "m");
  print("min clearance", clr, "m");
  std::printf("  replans %d, failures %d (%.2f %%)\n", replans, failures,
              replans ? 100.0 * failures / replans : 0.0);
  for (const auto& [k, n] : fallbacks) std::printf("    fallback %-16s %d\n", k.c_str(), n);
  for (const auto& [k, n] : reasons) std::printf("    failed: %-60s %d\n", k.c_str(), n);
  std::printf("  replan time: median %.2f ms, p95 %.2f ms, worst %.2f ms (seed %u)\n", ms.median,
              ms.p95, worst_ms, worst_seed);
  if (!update_ms.empty()) {
    std::printf("  online map, %zu scans: update median %.2f ms, p95 %.2f ms, max %.2f ms (wall)\n",
                update_ms.size(), upd.median, upd.p95, upd.max);
    std::printf(
        "  update + replan per scan cycle, median / p95 / p99 / max: wall %.2f / %.2f / %.2f / "
        "%.2f ms, thread CPU %.2f / %.2f / %.2f / %.2f ms\n",
        cyc.median, cyc.p95, cyc.p99, cyc.max, cyc_cpu.median, cyc_cpu.p95, cyc_cpu.p99,
        cyc_cpu.max);
  }
  if (!json_path.empty()) {
    std::ofstream f(json_path);
    f << "{\n  \"worlds\": " << worlds << ",\n  \"redrawn\": " << redraws
      << ",\n  \"collisions\": " << collisions
      << ",\n  \"worlds_with_collisions\": " << collided_worlds
      << ",\n  \"in_frame_fraction\": " << json(frame) << ",\n  \"min_clearance_m\": " << json(clr)
      << ",\n  \"occlusion_ratio\": " << json(occ) << ",\n  \"mean_visibility_m\": " << json(vis)
      << ",\n  \"replans\": " << replans << ",\n  \"replan_failures\": " << failures
      << ",\n  \"fallbacks\": {";
    bool first = true;
    for (const auto& [k, n] : fallbacks)
      f << (first ? "" : ", ") << "\"" << k << "\": " << n, first = false;
    f << "},\n  \"replan_ms\": " << json(ms) << ",\n  \"worst_replan_ms\": " << worst_ms
      << ",\n  \"worst_replan_seed\": " << worst_seed << ",\n  \"map_scans\": " << update_ms.size()
      << ",\n  \"map_update_ms\": " << json(upd) << ",\n  \"map_cycle_ms\": " << json(cyc)
      << ",\n  \"map_cycle_cpu_ms\": " << json(cyc_cpu) << ",\n  \"per_world\": [\n    "
      << per_world.str() << "\n  ]\n}\n";
  }
  return collisions > 0 ? 2 : 0;
}

int soak(double duration, unsigned seed, RandomChaseSpec spec, const std::string& dir,
         const std::string& planner, const std::string& json_path) {
  // Size the loop count from one lap, then regenerate (same seed: the same world and route).
  spec.loops = 2;
  RandomChase rc = generateRandomChase(seed, spec, dir, planner);
  const double speed = rc.scenario.target_options.speed;
  const double lap = rc.route_length / 2;
  spec.loops = static_cast<int>(std::ceil(duration * speed / lap)) + 1;
  rc = generateRandomChase(seed, spec, dir, planner);
  Scenario& sc = rc.scenario;
  sc.simulation.duration = duration;
  sc.simulation.harness.max_duration = std::max(sc.simulation.harness.max_duration, duration);
  std::printf("soak: world %u, lap %.1f m at %.2f m/s (%d laps), %.0f s simulated\n", seed, lap,
              speed, spec.loops, duration);
  std::vector<std::pair<double, double>> rss;  // (t, MB)
  double next = 0;
  constexpr double kRssPeriod = 60.0;  // [s] simulated
  mrpt::system::CTicTac wall;
  const RunRecord rec = simulate(sc, [&](double t, double total) {
    if (t + 1e-9 < next && t < total) return;
    next += kRssPeriod;
    rss.push_back({t, residentMb()});
    std::fprintf(stderr, "\r  %6.0f / %6.0f s simulated, RSS %.1f MB", t, total, rss.back().second);
  });
  std::fprintf(stderr, "\n");
  const double wall_s = wall.Tac();
  const RunMetrics m = computeMetrics(rec);
  // Replan time at the start and the end (first and last 10 % of the replans).
  std::vector<double> ms;
  for (const auto& r : rec.replans)
    if (r.total_ms > 0) ms.push_back(r.total_ms);
  const std::size_t tenth = std::max<std::size_t>(1, ms.size() / 10);
  const Distribution head = distribution({ms.begin(), ms.begin() + tenth});
  const Distribution tail = distribution({ms.end() - tenth, ms.end()});
  // Median replan time in each tenth of the run (simulated time): a drift shows as a trend.
  std::vector<double> tenths;
  for (int k = 0; k < 10; ++k) {
    std::vector<double> w;
    for (const auto& r : rec.replans)
      if (r.total_ms > 0 && r.t >= k * m.sim_duration_s / 10 &&
          r.t < (k + 1) * m.sim_duration_s / 10)
        w.push_back(r.total_ms);
    tenths.push_back(distribution(w).median);
  }
  const double rec_mb = recordMb(rec);
  // RSS after the first minute (warm caches) against the end; the run record grows with the
  // run (it keeps every sample), so its size is reported beside the RSS growth.
  const double rss0 = rss.size() > 1 ? rss[1].second : rss.front().second, rss1 = rss.back().second;
  const double t0 = rss.size() > 1 ? rss[1].first : rss.front().first;
  const double rec_growth = rec_mb * (1.0 - t0 / std::max(1.0, m.sim_duration_s));
  std::printf(
      "  simulated %.0f s in %.0f s wall; observations %zu, replans %d (failed %d, fallbacks %d)\n",
      m.sim_duration_s, wall_s, rec.observations.size(), m.replans, m.replan_failures, m.fallbacks);
  std::printf(
      "  collisions %d, min clearance %.3f m, occlusion %.1f s (%.2f %%), mean psi %.3f m\n",
      m.collisions, m.min_clearance_m, m.occlusion_duration_s,
      100 * m.occlusion_duration_s / m.sim_duration_s, m.mean_visibility_m);
  std::printf(
      "  RSS at t = %.0f s: %.1f MB, at the end: %.1f MB (growth %.1f MB); the run record, which "
      "keeps every "
      "sample and replan, grew by about %.1f MB meanwhile; growth not explained by it: %.1f MB\n",
      t0, rss0, rss1, rss1 - rss0, rec_growth, std::max(0.0, rss1 - rss0 - rec_growth));
  std::printf(
      "  replan time, first 10 %%: median %.2f ms, p95 %.2f ms; last 10 %%: median %.2f ms, p95 "
      "%.2f ms "
      "(drift of the median %+.1f %%)\n",
      head.median, head.p95, tail.median, tail.p95, 100 * (tail.median / head.median - 1));
  std::printf("  replan time median per tenth of the run [ms]:");
  for (double x : tenths) std::printf(" %.2f", x);
  std::printf("\n");
  if (!json_path.empty()) {
    std::ofstream f(json_path);
    f << "{\n  \"sim_duration_s\": " << m.sim_duration_s << ",\n  \"wall_s\": " << wall_s
      << ",\n  \"observations\": " << rec.observations.size() << ",\n  \"replans\": " << m.replans
      << ",\n  \"replan_failures\": " << m.replan_failures << ",\n  \"fallbacks\": " << m.fallbacks
      << ",\n  \"collisions\": " << m.collisions
      << ",\n  \"min_clearance_m\": " << m.min_clearance_m << ",\n  \"rss_start_mb\": " << rss0
      << ",\n  \"rss_end_mb\": " << rss1 << ",\n  \"record_growth_mb\": " << rec_growth
      << ",\n  \"replan_ms_first_tenth\": " << json(head)
      << ",\n  \"replan_ms_last_tenth\": " << json(tail)
      << ",\n  \"replan_ms_median_per_tenth\": [";
    for (std::size_t i = 0; i < tenths.size(); ++i) f << (i ? ", " : "") << tenths[i];
    f << "],\n  \"rss_mb\": [";
    for (std::size_t i = 0; i < rss.size(); ++i)
      f << (i ? ", " : "") << "[" << rss[i].first << ", " << rss[i].second << "]";
    f << "]\n}\n";
  }
  return m.collisions > 0 ? 2 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    TCLAP::CmdLine cmd(
        "cinechaser_stress: random dense worlds (stress) or one long looping chase (soak)", ' ',
        "0.1");
    TCLAP::ValueArg<int> worlds("", "worlds", "number of random worlds (stress)", false, 20, "N",
                                cmd);
    TCLAP::ValueArg<double> soak_s("", "soak", "soak: simulated seconds of one looping chase",
                                   false, 0, "SECONDS", cmd);
    TCLAP::ValueArg<unsigned> seed("", "first-seed", "seed of the first world", false, 1, "S", cmd);
    TCLAP::ValueArg<int> vias("", "via-points", "random via-points per route", false, 4, "K", cmd);
    TCLAP::ValueArg<std::string> dir("", "dir", "folder for the generated worlds and scenarios",
                                     false, "/tmp/cinechaser_stress", "DIR", cmd);
    TCLAP::ValueArg<std::string> planner("", "planner",
                                         "planner INI every scenario includes (config/planner.ini)",
                                         true, "", "FILE", cmd);
    TCLAP::ValueArg<std::string> json_out("", "json", "write the figures as JSON to FILE", false,
                                          "", "FILE", cmd);
    cmd.parse(argc, argv);
    if (worlds.getValue() < 1) throw std::runtime_error("--worlds must be >= 1");
    if (vias.getValue() < 1) throw std::runtime_error("--via-points must be >= 1");
    std::filesystem::create_directories(dir.getValue());
    RandomChaseSpec spec;
    spec.via_points = vias.getValue();
    const std::string planner_ini = std::filesystem::absolute(planner.getValue()).string();
    if (soak_s.getValue() > 0)
      return soak(soak_s.getValue(), seed.getValue(), spec, dir.getValue(), planner_ini,
                  json_out.getValue());
    return stress(worlds.getValue(), seed.getValue(), spec, dir.getValue(), planner_ini,
                  json_out.getValue());
  } catch (const TCLAP::ArgException& e) {
    std::fprintf(stderr, "cinechaser_stress: bad argument %s: %s\n", e.argId().c_str(),
                 e.error().c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cinechaser_stress: error: %s\n", e.what());
    return 1;
  }
}
