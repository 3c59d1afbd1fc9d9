#include <cinechaser/simulation/SimulationOptions.h>

#include <cmath>

namespace cinechaser {
namespace {

const ChoiceNames<TrackingModel> kTrackingModelNames = {
    {TrackingModel::kExact, "exact"}, {TrackingModel::kSecondOrder, "second_order"}};
using TargetType = TargetOptions::Type;
const ChoiceNames<TargetType> kTargetTypeNames = {{TargetType::kScripted, "scripted"},
                                                  {TargetType::kCsv, "csv"},
                                                  {TargetType::kInterpolator, "interpolator"},
                                                  {TargetType::kRawlog, "rawlog"},
                                                  {TargetType::kMrptNav, "mrpt_nav"}};

}  // namespace

const char* toString(TrackingModel model) { return choiceName(model, kTrackingModelNames); }
const char* toString(TargetOptions::Type type) { return choiceName(type, kTargetTypeNames); }

void SimulationOptions::loadFromConfigFile(const mrpt::config::CConfigFileBase& c,
                                           const std::string& s) {
  harness.load(c, s);
  MRPT_LOAD_CONFIG_VAR(duration, double, c, s);
  MRPT_LOAD_CONFIG_VAR(tail, double, c, s);
  MRPT_LOAD_CONFIG_VAR(observation_rate, double, c, s);
  MRPT_LOAD_CONFIG_VAR(noise_std, double, c, s);
  MRPT_LOAD_CONFIG_VAR(dropout_probability, double, c, s);
  MRPT_LOAD_CONFIG_VAR(seed, int, c, s);
  loadChoice(c, s, "chaser_model", chaser_model, kTrackingModelNames);
  MRPT_LOAD_CONFIG_VAR(tracking_frequency, double, c, s);
  MRPT_LOAD_CONFIG_VAR(tracking_damping, double, c, s);
}

void SimulationOptions::saveToConfigFile(mrpt::config::CConfigFileBase& c,
                                         const std::string& s) const {
  harness.save(c, s);
  MRPT_SAVE_CONFIG_VAR_COMMENT(duration,
                               "[s] simulated time; 0: until the target path ends plus tail");
  MRPT_SAVE_CONFIG_VAR_COMMENT(tail, "[s] extra time after the target path ends");
  MRPT_SAVE_CONFIG_VAR_COMMENT(observation_rate, "[Hz] target observations per second");
  MRPT_SAVE_CONFIG_VAR_COMMENT(noise_std, "[m] Gaussian noise per observed coordinate");
  MRPT_SAVE_CONFIG_VAR_COMMENT(dropout_probability, "probability that an observation is lost");
  MRPT_SAVE_CONFIG_VAR_COMMENT(seed, "seed of noise and dropouts");
  saveChoice(c, s, "chaser_model", chaser_model, kTrackingModelNames,
             "exact: on the reference | second_order: PD tracking");
  MRPT_SAVE_CONFIG_VAR_COMMENT(tracking_frequency,
                               "[rad/s] natural frequency of second_order tracking");
  MRPT_SAVE_CONFIG_VAR_COMMENT(tracking_damping, "damping ratio of second_order tracking");
}

void SimulationOptions::validate(const std::string& s) const {
  harness.validate(s);
  requireOption(duration >= 0 && std::isfinite(duration), s, "duration", duration, "must be >= 0");
  requireOption(tail >= 0, s, "tail", tail, "must be >= 0");
  requireOption(observation_rate > 0 && observation_rate <= 1000, s, "observation_rate",
                observation_rate, "must be in (0, 1000] Hz");
  requireOption(noise_std >= 0, s, "noise_std", noise_std, "must be >= 0");
  requireOption(dropout_probability >= 0 && dropout_probability < 1, s, "dropout_probability",
                dropout_probability, "must be in [0, 1)");
  requireOption(tracking_frequency > 0 && tracking_frequency <= 1000, s, "tracking_frequency",
                tracking_frequency, "must be in (0, 1000] Hz");
  requireOption(tracking_damping > 0, s, "tracking_damping", tracking_damping, "must be > 0");
}

void TargetOptions::loadFromConfigFile(const mrpt::config::CConfigFileBase& c,
                                       const std::string& s) {
  loadChoice(c, s, "type", type, kTargetTypeNames);
  waypoints = c.read_string(s, "waypoints", waypoints);
  via_points = c.read_string(s, "via_points", via_points);
  MRPT_LOAD_CONFIG_VAR(speed, double, c, s);
  speed_factors = c.read_string(s, "speed_factors", speed_factors);
  pauses = c.read_string(s, "pauses", pauses);
  file = c.read_string(s, "file", file);
  sensor_label = c.read_string(s, "sensor_label", sensor_label);
  MRPT_LOAD_CONFIG_VAR(z_offset, double, c, s);
  if (via_points.find_first_not_of(" \t") == std::string::npos) via_points = "auto";
}

bool TargetOptions::fromFile() const {
  return type == Type::kCsv || type == Type::kInterpolator || type == Type::kRawlog;
}

void TargetOptions::saveToConfigFile(mrpt::config::CConfigFileBase& c, const std::string& s) const {
  saveChoice(c, s, "type", type, kTargetTypeNames,
             "scripted | csv | interpolator | rawlog | mrpt_nav");
  MRPT_SAVE_CONFIG_VAR_COMMENT(waypoints, "scripted: x y z; x y z; ... [m]");
  MRPT_SAVE_CONFIG_VAR_COMMENT(
      via_points,
      "auto (scripted: the waypoints after the first; file targets: placed along the path by "
      "[via_points]) | none | x y z; x y z; ... [m]");
  MRPT_SAVE_CONFIG_VAR_COMMENT(speed, "[m/s] scripted nominal speed");
  MRPT_SAVE_CONFIG_VAR_COMMENT(speed_factors, "scripted per-segment speed multipliers");
  MRPT_SAVE_CONFIG_VAR_COMMENT(pauses, "[s] scripted wait at each waypoint");
  MRPT_SAVE_CONFIG_VAR_COMMENT(file, "csv/interpolator/rawlog trajectory file");
  MRPT_SAVE_CONFIG_VAR_COMMENT(sensor_label,
                               "rawlog: sensor label of the target CObservationRobotPose");
  MRPT_SAVE_CONFIG_VAR_COMMENT(z_offset,
                               "[m] csv/interpolator/rawlog: added to the z of every position");
}

void TargetOptions::validate(const std::string& s) const {
  requireOption(speed > 0 && std::isfinite(speed), s, "speed", speed, "must be > 0");
  if (type == Type::kScripted || type == Type::kMrptNav) {
    requireOption(parsePointList(waypoints, s, "waypoints").size() >= 2, s, "waypoints", waypoints,
                  std::string("needs at least 2 points (the start, then the route) for a ") +
                      toString(type) + " target");
  } else {
    requireOption(!file.empty(), s, "file", "(empty)",
                  std::string("is required for type ") + toString(type));
  }
  if (via_points != "auto" && via_points != "none") parsePointList(via_points, s, "via_points");
  requireOption(std::isfinite(z_offset) && std::fabs(z_offset) <= 1e4, s, "z_offset", z_offset,
                "must be finite, at most 1e4 m in magnitude");
  requireOption(z_offset == 0 || fromFile(), s, "z_offset", z_offset,
                std::string("applies to csv, interpolator and rawlog targets only; a ") +
                    toString(type) + " target takes its heights from waypoints");
  parseNumberList(speed_factors, s, "speed_factors");
  parseNumberList(pauses, s, "pauses");
}

}  // namespace cinechaser
