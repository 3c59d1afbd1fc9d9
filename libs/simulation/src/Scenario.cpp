#include "MappingSection.h"

#include <cinechaser/io/AtomicFile.h>
#include <cinechaser/io/TrajectoryFiles.h>
#include <cinechaser/prediction/PredictionEvaluation.h>
#include <cinechaser/simulation/ReactiveTarget.h>
#include <cinechaser/simulation/Scenario.h>
#include <cinechaser/simulation/ScenarioChecks.h>
#include <cinechaser/simulation/ScriptedTarget.h>
#include <cinechaser/world/WorldMap.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <map>
#include <sstream>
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

// The default name is empty (not the file stem), so that the strict loader never takes a stem
// such as "2024" or "nan" for the type of the key.
struct ScenarioOptions : public StageOptions {
  std::string name;  ///< run name and output folder (empty: the INI file's stem)
  void loadFromConfigFile(const mrpt::config::CConfigFileBase& c, const std::string& s) override {
    name = c.read_string(s, "name", name);
  }
  void saveToConfigFile(mrpt::config::CConfigFileBase& c, const std::string& s) const override {
    MRPT_SAVE_CONFIG_VAR_COMMENT(name, "run name and output folder (empty: the INI file's stem)");
  }
  void validate(const std::string& s) const override {
    if (!name.empty())
      requireOption(runNameProblem(name).empty(), s, "name", name, runNameProblem(name));
  }
};

PiecewiseLinearTrajectory targetMotion(const TargetOptions& t, const std::string& base_dir,
                                       const mrpt::config::CConfigFileBase& cfg,
                                       const OccupancyGrid& grid) {
  if (t.type == TargetOptions::Type::kMrptNav) {  // MRPT's navigator drives a diff-drive robot
    ReactiveTargetOptions ro;
    loadOptionsStrict(ro, cfg, "target.mrpt_nav");
    const auto w = parsePointList(t.waypoints, "target", "waypoints");
    const ReactiveTargetInput in{&grid, w.front(), {w.begin() + 1, w.end()}};
    const ReactiveTargetResult res = simulateReactiveTarget(in, ro, cfg);
    if (res.status != ReactiveTargetResult::Status::kCompleted)
      throw std::runtime_error(
          std::string("[target] type = mrpt_nav: MRPT's navigator did not complete the route (") +
          toString(res.status) + "): " + res.message);
    return res.trajectory;
  }
  if (t.type == TargetOptions::Type::kScripted) {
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
  const TimedPoints pts = t.type == TargetOptions::Type::kCsv ? readTrajectoryCsv(path)
                          : t.type == TargetOptions::Type::kInterpolator
                              ? readTrajectoryPoseInterpolator(path)
                              : readTrajectoryRawlog(path, t.sensor_label);
  if (pts.empty()) throw ConfigError("[target] file = " + path + ": no trajectory points");
  TimedPoints lifted = pts;
  for (auto& p : lifted) p.position.z += t.z_offset;
  return PiecewiseLinearTrajectory::fromTimedPoints(lifted);
}

// Coordinates far outside the map make some line-of-sight and distance queries unbounded: the
// target must stay near the map (nearMap).
void requireTargetNearMap(const std::vector<mrpt::math::TPoint3D>& points,
                          const std::vector<double>& times, const mrpt::math::TBoundingBox& g,
                          const TargetOptions& t) {
  const auto hi = g.max;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    if (nearMap(p, g)) continue;
    std::ostringstream os;
    os << "[target] "
       << (t.type == TargetOptions::Type::kScripted || t.type == TargetOptions::Type::kMrptNav
               ? "waypoints"
               : "file = " + t.file)
       << ": point " << i + 1;
    if (i < times.size()) os << " (t = " << times[i] << " s)";
    os << " at (" << p.x << ", " << p.y << ", " << p.z << ") is more than " << kTargetMapMargin
       << " m outside the map's bounds (" << g.min.x << ", " << g.min.y << ", " << g.min.z
       << ") .. (" << hi.x << ", " << hi.y << ", " << hi.z << ")";
    throw ConfigError(os.str());
  }
}

}  // namespace

void loadMappingSection(const mrpt::config::CConfigFileBase& cfg, const std::string& base_dir,
                        Scenario& sc) {
  loadOptionsStrict(sc.mapping, cfg, "mapping");
  if (sc.mapping.mode != MappingOptions::Mode::kOnline) return;
  const GridGeometry& g = sc.collision_grid.geometry();
  const GridGeometry& v = sc.visibility_grid.geometry();
  if (g.nx != v.nx || g.ny != v.ny || g.nz != v.nz || g.resolution != v.resolution ||
      g.min.distanceTo(v.min) > 1e-9)
    throw ConfigError(
        "[mapping] mode = online: [world.collision] and [world.visibility] must give the same "
        "grid (resolution and region): the online map keeps both fields on one grid");
  if (sc.mapping.prior.empty()) return;
  const std::string path = resolvePath(base_dir, sc.mapping.prior);
  const auto ends = [&](const std::string& ext) {
    return path.size() >= ext.size() &&
           path.compare(path.size() - ext.size(), ext.size(), ext) == 0;
  };
  WorldMap prior = ends(".bt")    ? WorldMap::loadOctoMap(path)
                   : ends(".ini") ? WorldMap::loadPrimitives(path)
                                  : throw ConfigError("[mapping] prior = " + sc.mapping.prior +
                                                      ": must be an octomap .bt or a primitives "
                                                      ".ini file");
  const GridGeometry on = onlineMapGeometry(g);
  RasterOptions ro;
  ro.resolution = on.resolution;
  ro.region = RasterOptions::Region::kBox;
  ro.region_min = on.min;
  ro.region_max = on.max();
  auto grid = std::make_shared<OccupancyGrid>(prior.rasterize(ro));
  const GridGeometry& p = grid->geometry();
  if (p.nx != on.nx || p.ny != on.ny || p.nz != on.nz || p.min.distanceTo(on.min) > 1e-9)
    throw ConfigError("[mapping] prior = " + sc.mapping.prior +
                      ": its grid does not line up with the online map's grid");
  sc.mapping_prior = std::move(grid);
}

GridGeometry onlineMapGeometry(const GridGeometry& truth) {
  constexpr double kAligned = 1e-6;  // [cells] OnlineMap's tolerance on its corner
  GridGeometry g = truth;
  double* corner[3] = {&g.min.x, &g.min.y, &g.min.z};
  int* cells[3] = {&g.nx, &g.ny, &g.nz};
  for (int a = 0; a < 3; ++a) {
    const double q = *corner[a] / g.resolution;
    if (std::abs(q - std::round(q)) <= kAligned) continue;
    *corner[a] = std::floor(q) * g.resolution;
    ++*cells[a];
  }
  return g;
}

bool nearMap(const mrpt::math::TPoint3D& p, const mrpt::math::TBoundingBox& b) {
  const auto near = [](double v, double lo, double hi) {
    return v >= lo - kTargetMapMargin && v <= hi + kTargetMapMargin;  // false for NaN
  };
  return near(p.x, b.min.x, b.max.x) && near(p.y, b.min.y, b.max.y) && near(p.z, b.min.z, b.max.z);
}

bool nearMap(const mrpt::math::TPoint3D& p, const GridGeometry& g) {
  return nearMap(p, mrpt::math::TBoundingBox(g.min, g.max()));
}

const std::vector<std::string>& scenarioSections() {
  static const std::vector<std::string> s = [] {
    std::vector<std::string> v = {
        "scenario",  "world",           "world.collision", "world.visibility",
        "target",    "target.mrpt_nav", "camera",          "simulation",
        "pipeline",  "prediction",      "preplanner",      "smoother",
        "navigator", "via_points",      "output",          "mapping"};
    const auto& mrpt =
        reactiveNavigationSections();  // read by MRPT itself for [target] type = mrpt_nav
    v.insert(v.end(), mrpt.begin(), mrpt.end());
    return v;
  }();
  return s;
}

void applyOverrides(mrpt::config::CConfigFileMemory& cfg,
                    const std::vector<std::string>& overrides) {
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
    const std::string section = lhs.substr(0, dot), key = lhs.substr(dot + 1),
                      value = o.substr(eq + 1);
    if (std::find(known.begin(), known.end(), section) == known.end())
      throw ConfigError("override '" + o + "': unknown section [" + section + "]");
    cfg.write(section, key, value);
  }
}

std::string resolveFileOption(
    mrpt::config::CConfigFileMemory& cfg, const std::map<std::string, std::string>& dirs,
    const std::string& section, const std::string& key, const std::string& default_dir,
    const std::function<std::string(const std::string&, const std::string&)>& resolve) {
  const std::string v = cfg.read_string(section, key, "");
  if (v.empty()) return {};
  const auto it = dirs.find(section + "." + key);
  const std::string abs =
      std::filesystem::absolute(resolve(it != dirs.end() ? it->second : default_dir, v))
          .lexically_normal()
          .string();
  cfg.write(section, key, abs);
  return abs;
}

void loadChaseSections(const mrpt::config::CConfigFileBase& cfg, Scenario& sc) {
  sc.chase.load(cfg);
  loadOptionsStrict(sc.navigator, cfg, "navigator");
}

FlightEnvelope flightEnvelope(const std::vector<mrpt::math::TPoint3D>& path,
                              const ChaseOptions& chase, const HarnessOptions& harness) {
  const auto& pp = chase.preplanner;
  auto box = mrpt::math::TBoundingBox::PlusMinusInfinity();
  for (const auto& p : path) box.updateWithPoint(p);
  if (path.empty()) throw std::invalid_argument("flightEnvelope: the target's path holds no point");
  const double reach = std::max(pp.d_u, harness.start_distance) + kEnvelopeSlack;
  const double top = std::min(pp.max_altitude, box.max.z + chase.pipeline.target_height + pp.d_u);
  FlightEnvelope e;
  e.box.min = {box.min.x - reach, box.min.y - reach, std::min(box.min.z, pp.min_altitude)};
  e.box.max = {box.max.x + reach, box.max.y + reach, std::max(top, box.max.z)};
  if (harness.chaser_start != "behind") {
    const auto start = parsePointList(harness.chaser_start, "simulation", "chaser_start").at(0);
    e.box = e.box.unionWith({start, start});
  }
  return e;
}

void rasterizeWorld(const WorldMap& world, const mrpt::config::CConfigFileBase& cfg, Scenario& sc,
                    const FlightEnvelope* envelope) {
  RasterOptions rc = RasterOptions::collisionDefaults(), rv = RasterOptions::visibilityDefaults();
  loadOptionsStrict(rc, cfg, "world.collision");
  loadOptionsStrict(rv, cfg, "world.visibility");
  sc.world_description = world.description();
  sc.map_bounds = world.bounds();
  const auto rasterize = [&](const RasterOptions& o, const char* section, FloorDetection* floor) {
    try {
      return world.rasterize(o, floor, envelope);
    } catch (const std::invalid_argument& e) {
      std::ostringstream os;
      os << "[" << section << "] resolution = " << o.resolution
         << ", region = " << toString(o.region) << ", max_memory_gb = " << o.max_memory_gb << ": "
         << e.what();
      throw ConfigError(os.str());
    }
  };
  sc.collision_grid = rasterize(rc, "world.collision", nullptr);
  FloorDetection floor;
  sc.visibility_grid = rasterize(rv, "world.visibility", &floor);
  if (rv.floor_auto) sc.world_description += "; visibility field: " + floor.description();
  mrpt::math::TBoundingBox content;
  if (envelope && world.contentBounds(content)) {
    const double thickness = content.max.z - content.min.z,
                 band = envelope->box.max.z - envelope->box.min.z;
    if (thickness < kThinMapShare * band) {
      std::ostringstream os;
      os << std::fixed << std::setprecision(2) << "the map's content is " << thickness
         << " m thick in z (z = " << content.min.z << " .. " << content.max.z
         << " m), thinner than half the flight band (z = " << envelope->box.min.z << " .. "
         << envelope->box.max.z
         << " m): a 2D map (laser scans in a simplemap or a point map) read as 3D is a slab, "
            "not walls, and the space above and below it is free; set [world] extrude = true "
            "(walls of [world] wall_height), give a 3D map in [world] path, or replay a 2D-laser "
            "rawlog with [playback.map] source = laser_scans";
      sc.warnings.push_back(os.str());
    }
  }
}

void computeFields(Scenario& sc, bool shared_field) {
  sc.collision = std::make_shared<const Esdf>(Esdf::compute(sc.collision_grid));
  sc.visibility =
      shared_field ? sc.collision : std::make_shared<const Esdf>(Esdf::compute(sc.visibility_grid));
}

Scenario loadScenario(const std::string& ini_path, const std::vector<std::string>& overrides) {
  mrpt::config::CConfigFileMemory cfg;
  std::map<std::string, std::string> dirs;
  loadLayeredIni(ini_path, cfg, &dirs);
  applyOverrides(cfg, overrides);
  // Relative map/target files are resolved against the folder of the file that named them.
  const std::string base = dirOf(ini_path);
  resolveFileOption(cfg, dirs, "world", "path", base);
  resolveFileOption(cfg, dirs, "target", "file", base);
  resolveFileOption(cfg, dirs, "mapping", "prior", base);
  Scenario sc = loadScenario(cfg, base, stem(ini_path));
  sc.ini_path = ini_path;
  return sc;
}

Scenario loadScenario(const mrpt::config::CConfigFileMemory& cfg, const std::string& base_dir,
                      const std::string& default_name) {
  requireKnownSections(cfg, scenarioSections(), "");
  Scenario sc;
  ScenarioOptions so;
  loadOptionsStrict(so, cfg, "scenario");
  sc.name = so.name.empty() ? default_name : so.name;
  requireOption(runNameProblem(sc.name).empty(), "scenario", "name", sc.name,
                runNameProblem(sc.name) + " (taken from the INI file's name when not set)");
  loadChaseSections(cfg, sc);
  loadOptionsStrict(sc.simulation, cfg, "simulation");
  loadOptionsStrict(sc.target_options, cfg, "target");

  const WorldMap world = WorldMap::fromConfig(cfg, "world", base_dir);
  const std::string& via = sc.target_options.via_points;
  const bool from_waypoints = sc.target_options.type == TargetOptions::Type::kScripted ||
                              sc.target_options.type == TargetOptions::Type::kMrptNav;
  if (via == "auto" && from_waypoints) {
    const auto w = parsePointList(sc.target_options.waypoints, "target", "waypoints");
    sc.via_points.assign(w.begin() + 1, w.end());
  } else if (via != "auto" && via != "none") {
    sc.via_points = parsePointList(via, "target", "via_points");
  }
  {
    const auto b = world.bounds();
    for (const auto& v : sc.via_points) {
      requireOption(nearMap(v, b), "target", "via_points", v.asString(),
                    "more than 100 m outside the map's bounds " + b.min.asString() + " .. " +
                        b.max.asString());
    }
  }
  // MRPT's navigator drives the target on the collision grid: its envelope is the waypoints'.
  if (sc.target_options.type == TargetOptions::Type::kMrptNav) {
    const auto w = parsePointList(sc.target_options.waypoints, "target", "waypoints");
    requireTargetNearMap(w, {}, world.bounds(), sc.target_options);
    const FlightEnvelope envelope = flightEnvelope(w, sc.chase, sc.simulation.harness);
    rasterizeWorld(world, cfg, sc, &envelope);
    sc.target = targetMotion(sc.target_options, base_dir, cfg, sc.collision_grid);
  } else {
    sc.target = targetMotion(sc.target_options, base_dir, cfg, sc.collision_grid);
    requireTargetNearMap(sc.target.points(), sc.target.times(), world.bounds(), sc.target_options);
    if (via == "auto") {  // as playback places them along the observed path
      ViaPointPlacementOptions placement;
      loadOptionsStrict(placement, cfg, "via_points");
      TimedPoints path;
      for (std::size_t i = 0; i < sc.target.size(); ++i)
        path.push_back({addSeconds(Timestamp{}, sc.target.times()[i]), sc.target.points()[i]});
      sc.via_points = placeViaPoints(path, placement);
    }
    const FlightEnvelope envelope =
        flightEnvelope(sc.target.points(), sc.chase, sc.simulation.harness);
    rasterizeWorld(world, cfg, sc, &envelope);
  }
  computeFields(sc);
  loadMappingSection(cfg, base_dir, sc);
  CheckKeys keys;
  keys.target_keys = sc.target_options.type == TargetOptions::Type::kScripted ||
                             sc.target_options.type == TargetOptions::Type::kMrptNav
                         ? "[target] waypoints"
                         : "[target] file, z_offset";
  keys.frame_keys = keys.target_keys + " (the positions must be in the map's frame)";
  const auto found = checkBeforeRun(sc, sc.simulation.harness, keys);
  sc.warnings.insert(sc.warnings.end(), found.begin(), found.end());
  sc.config.setContent(cfg.getContent());
  return sc;
}

}  // namespace cinechaser
