#include <cinechaser/io/TrajectoryFiles.h>
#include <cinechaser/simulation/ReactiveTarget.h>
#include <cinechaser/simulation/Scenario.h>
#include <cinechaser/simulation/ScriptedTarget.h>
#include <cinechaser/world/WorldMap.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <stdexcept>

namespace cinechaser {
namespace {

std::string stem(const std::string& path) {
  const auto slash = path.find_last_of('/');
  std::string f = slash == std::string::npos ? path : path.substr(slash + 1);
  const auto dot = f.find_last_of('.');
  return dot == std::string::npos ? f : f.substr(0, dot);
}

std::string dirOf(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string(".") : path.substr(0, slash);
}

struct ScenarioOptions : public StageOptions {
  std::string name;  ///< scenario name
  void loadFromConfigFile(const mrpt::config::CConfigFileBase& c, const std::string& s) override {
    name = c.read_string(s, "name", name);
  }
  void saveToConfigFile(mrpt::config::CConfigFileBase& c, const std::string& s) const override {
    MRPT_SAVE_CONFIG_VAR_COMMENT(name, "scenario name");
  }
  void validate(const std::string&) const override {}
};

PiecewiseLinearTrajectory targetMotion(const TargetOptions& t, const std::string& base_dir,
                                       const mrpt::config::CConfigFileBase& cfg, const OccupancyGrid& grid) {
  if (t.type == "mrpt_nav") {  // MRPT's reactive navigator drives a diff-drive robot through the waypoints
    ReactiveTargetOptions ro;
    loadOptionsStrict(ro, cfg, "target.mrpt_nav");
    const auto w = parsePointList(t.waypoints, "target", "waypoints");
    const ReactiveTargetInput in{&grid, w.front(), {w.begin() + 1, w.end()}};
    const ReactiveTargetResult res = simulateReactiveTarget(in, ro, cfg);
    if (res.status != ReactiveTargetResult::Status::kCompleted)
      throw std::runtime_error(std::string("[target] type = mrpt_nav: MRPT's navigator did not complete the route (") +
                               toString(res.status) + "): " + res.message);
    return res.trajectory;
  }
  if (t.type == "scripted") {
    ScriptedTargetSpec spec;
    spec.waypoints = parsePointList(t.waypoints, "target", "waypoints");
    spec.speed = t.speed;
    spec.speed_factors = parseNumberList(t.speed_factors, "target", "speed_factors");
    spec.pauses = parseNumberList(t.pauses, "target", "pauses");
    try {
      return scriptedTargetTrajectory(spec);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(std::string("[target] ") + e.what());
    }
  }
  const std::string path = resolvePath(base_dir, t.file);
  const TimedPoints pts = t.type == "csv"            ? readTrajectoryCsv(path)
                          : t.type == "interpolator" ? readTrajectoryPoseInterpolator(path)
                                                     : readTrajectoryRawlog(path, t.sensor_label);
  if (pts.empty()) throw ConfigError("[target] file = " + path + ": no trajectory points");
  std::vector<double> times;
  std::vector<mrpt::math::TPoint3D> points;
  for (const auto& p : pts) {
    times.push_back(secondsBetween(pts.front().stamp, p.stamp));
    points.push_back(p.position);
  }
  if (times.size() == 1) {  // a single pose: a stationary target
    times.push_back(1.0);
    points.push_back(points.front());
  }
  return PiecewiseLinearTrajectory(std::move(times), std::move(points));
}

}  // namespace

const std::vector<std::string>& scenarioSections() {
  static const std::vector<std::string> s = [] {
    std::vector<std::string> v = {"scenario", "world", "world.collision", "world.visibility", "target",
                                  "target.mrpt_nav", "camera", "simulation", "pipeline", "prediction",
                                  "preplanner", "smoother", "navigator"};
    const auto& mrpt = reactiveNavigationSections();  // read by MRPT itself for [target] type = mrpt_nav
    v.insert(v.end(), mrpt.begin(), mrpt.end());
    return v;
  }();
  return s;
}

void applyOverrides(mrpt::config::CConfigFileMemory& cfg, const std::vector<std::string>& overrides) {
  applyOverrides(cfg, overrides, scenarioSections());
}

void applyOverrides(mrpt::config::CConfigFileMemory& cfg, const std::vector<std::string>& overrides,
                    const std::vector<std::string>& known) {
  for (const auto& o : overrides) {
    const auto eq = o.find('=');
    const std::string lhs = eq == std::string::npos ? o : o.substr(0, eq);
    const auto dot = lhs.find_last_of('.');
    if (eq == std::string::npos || dot == std::string::npos || dot == 0 || dot + 1 == lhs.size())
      throw ConfigError("override '" + o + "': expected section.key=value");
    const std::string section = lhs.substr(0, dot), key = lhs.substr(dot + 1), value = o.substr(eq + 1);
    if (std::find(known.begin(), known.end(), section) == known.end())
      throw ConfigError("override '" + o + "': unknown section [" + section + "]");
    cfg.write(section, key, value);
  }
}

Scenario loadScenario(const std::string& ini_path, const std::vector<std::string>& overrides) {
  mrpt::config::CConfigFileMemory cfg;
  std::map<std::string, std::string> dirs;
  loadLayeredIni(ini_path, cfg, &dirs);
  applyOverrides(cfg, overrides);
  // Relative map/target files are resolved against the folder of the file that named them.
  std::string base = dirOf(ini_path);
  Scenario sc;
  {
    auto it = dirs.find("world.path");
    const std::string world_dir = it != dirs.end() ? it->second : base;
    it = dirs.find("target.file");
    const std::string target_dir = it != dirs.end() ? it->second : base;
    // Rewrite relative paths to absolute-from-here so that the generic loader needs one base.
    const std::string wp = cfg.read_string("world", "path", "");
    if (!wp.empty()) cfg.write("world", "path", std::filesystem::absolute(resolvePath(world_dir, wp)).lexically_normal().string());
    const std::string tf = cfg.read_string("target", "file", "");
    if (!tf.empty()) cfg.write("target", "file", std::filesystem::absolute(resolvePath(target_dir, tf)).lexically_normal().string());
  }
  sc = loadScenario(cfg, base, stem(ini_path));
  sc.ini_path = ini_path;
  return sc;
}

Scenario loadScenario(const mrpt::config::CConfigFileMemory& cfg, const std::string& base_dir,
                      const std::string& default_name) {
  std::vector<std::string> sections;
  cfg.getAllSections(sections);
  const auto& known = scenarioSections();
  for (const auto& s : sections)
    if (!s.empty() && std::find(known.begin(), known.end(), s) == known.end())
    {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      throw ConfigError("unknown section [" + s + "] (known sections: " + list + ")");
    }
  Scenario sc;
  ScenarioOptions so;
  so.name = default_name;
  loadOptionsStrict(so, cfg, "scenario");
  sc.name = so.name;
  sc.chase.load(cfg);
  loadOptionsStrict(sc.simulation, cfg, "simulation");
  loadOptionsStrict(sc.camera, cfg, "camera");
  loadOptionsStrict(sc.target_options, cfg, "target");

  const WorldMap world = WorldMap::fromConfig(cfg, "world", base_dir);
  sc.world_description = world.description();
  RasterOptions rc, rv;
  loadOptionsStrict(rc, cfg, "world.collision");
  loadOptionsStrict(rv, cfg, "world.visibility");
  sc.collision_grid = world.rasterize(rc);
  sc.visibility_grid = world.rasterize(rv);
  sc.collision = std::make_shared<const Esdf>(Esdf::compute(sc.collision_grid));
  sc.visibility = std::make_shared<const Esdf>(Esdf::compute(sc.visibility_grid));

  sc.target = targetMotion(sc.target_options, base_dir, cfg, sc.collision_grid);
  sc.via_points = parsePointList(sc.target_options.via_points, "target", "via_points");
  if (sc.via_points.empty() && (sc.target_options.type == "scripted" || sc.target_options.type == "mrpt_nav")) {
    const auto w = parsePointList(sc.target_options.waypoints, "target", "waypoints");
    sc.via_points.assign(w.begin() + 1, w.end());
  }
  sc.config.setContent(cfg.getContent());
  return sc;
}

}  // namespace cinechaser
