#include <cinechaser/world/MappingOptions.h>

namespace cinechaser {
namespace {

using Mode = MappingOptions::Mode;
using Look = MappingOptions::Look;
const ChoiceNames<Mode> kModeNames = {{Mode::kKnown, "known"}, {Mode::kOnline, "online"}};
const ChoiceNames<Look> kLookNames = {
    {Look::kForecast, "forecast"}, {Look::kTravel, "travel"}, {Look::kCamera, "camera"}};

}  // namespace

const char* toString(MappingOptions::Mode mode) { return choiceName(mode, kModeNames); }

void MappingOptions::loadFromConfigFile(const mrpt::config::CConfigFileBase& c,
                                        const std::string& s) {
  loadChoice(c, s, "mode", mode, kModeNames);
  MRPT_LOAD_CONFIG_VAR(range, double, c, s);
  MRPT_LOAD_CONFIG_VAR_DEGREES(hfov, c, s);
  MRPT_LOAD_CONFIG_VAR_DEGREES(vfov, c, s);
  MRPT_LOAD_CONFIG_VAR(rays_h, int, c, s);
  MRPT_LOAD_CONFIG_VAR(rays_v, int, c, s);
  MRPT_LOAD_CONFIG_VAR(rate, double, c, s);
  MRPT_LOAD_CONFIG_VAR(noise_std, double, c, s);
  MRPT_LOAD_CONFIG_VAR(seed, int, c, s);
  loadChoice(c, s, "look", look, kLookNames);
  MRPT_LOAD_CONFIG_VAR(prior, string, c, s);
  MRPT_LOAD_CONFIG_VAR(start_bubble, double, c, s);
  MRPT_LOAD_CONFIG_VAR(field_cap, double, c, s);
}

void MappingOptions::saveToConfigFile(mrpt::config::CConfigFileBase& c,
                                      const std::string& s) const {
  saveChoice(c, s, "mode", mode, kModeNames,
             "known: the whole map before the flight | online: built from the drone's scans");
  MRPT_SAVE_CONFIG_VAR_COMMENT(range, "[m] depth sensor's maximum range");
  MRPT_SAVE_CONFIG_VAR_DEGREES_COMMENT("hfov", hfov, "[deg] horizontal field of view");
  MRPT_SAVE_CONFIG_VAR_DEGREES_COMMENT("vfov", vfov, "[deg] vertical field of view");
  MRPT_SAVE_CONFIG_VAR_COMMENT(rays_h, "rays across the horizontal field of view");
  MRPT_SAVE_CONFIG_VAR_COMMENT(rays_v, "rays across the vertical field of view");
  MRPT_SAVE_CONFIG_VAR_COMMENT(rate, "[Hz] scans per second");
  MRPT_SAVE_CONFIG_VAR_COMMENT(noise_std, "[m] Gaussian noise on each measured range");
  MRPT_SAVE_CONFIG_VAR_COMMENT(seed, "seed of the range noise");
  saveChoice(c, s, "look", look, kLookNames,
             "forecast: every other scan towards the target's forecast, the others as travel"
             " | travel: along the horizontal velocity (else the camera) | camera");
  MRPT_SAVE_CONFIG_VAR_COMMENT(prior, "map known before the flight (.bt or primitives .ini)");
  MRPT_SAVE_CONFIG_VAR_COMMENT(start_bubble,
                               "[m] radius around the start counted free while unseen");
  MRPT_SAVE_CONFIG_VAR_COMMENT(field_cap, "[m] |phi| of both online fields is capped here");
}

void MappingOptions::validate(const std::string& s) const {
  requireOption(std::isfinite(range) && range > 0 && range <= 100, s, "range", range,
                "must be in (0, 100] m");
  requireOption(std::isfinite(hfov) && hfov > 0 && hfov < M_PI, s, "hfov", hfov * 180 / M_PI,
                "must be in (0, 180) deg");
  requireOption(std::isfinite(vfov) && vfov > 0 && vfov < M_PI, s, "vfov", vfov * 180 / M_PI,
                "must be in (0, 180) deg");
  requireOption(rays_h >= 1 && rays_h <= 4096, s, "rays_h", rays_h, "must be in [1, 4096]");
  requireOption(rays_v >= 1 && rays_v <= 4096, s, "rays_v", rays_v, "must be in [1, 4096]");
  requireOption(std::isfinite(rate) && rate > 0 && rate <= 1000, s, "rate", rate,
                "must be in (0, 1000] Hz");
  requireOption(std::isfinite(noise_std) && noise_std >= 0 && noise_std <= 10, s, "noise_std",
                noise_std, "must be in [0, 10] m");
  requireOption(std::isfinite(start_bubble) && start_bubble >= 0 && start_bubble <= 100, s,
                "start_bubble", start_bubble, "must be in [0, 100] m");
  requireOption(std::isfinite(field_cap) && field_cap > 0 && field_cap <= 1000, s, "field_cap",
                field_cap, "must be in (0, 1000] m");
}

}  // namespace cinechaser
