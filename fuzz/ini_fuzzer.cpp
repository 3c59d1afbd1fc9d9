// Fuzz target: the scenario INI loader (loadLayeredIni with [include], overrides-free
// loadScenario: every section, key and value, the world and the target motion).
#include <cinechaser/simulation/Scenario.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "FuzzTargets.h"

namespace cinechaser::fuzz {
namespace {

constexpr double kMaxCells = 4e6;  // larger grids are skipped (memory and time of one input)

// Files an input may name by relative path: a small world and a short trajectory.
void writeFixtures() {
  static const bool done = [] {
    std::ofstream(scratchDir() + "/world.ini")
        << "[bounds]\nmin = -2 -2 -0.2\nmax = 2 2 2\n"
           "[ground]\ntype = ground\nz = 0\nthickness = 0.2\nmin = -2 -2\nmax = 2 2\n"
           "[b]\ntype = box\ncenter = 0.5 0.5\nsize = 0.6 0.6\nheight = 1\n";
    std::ofstream(scratchDir() + "/target.csv")
        << "t,x,y,z\n0,-1,-1,0.3\n1,-0.5,-1,0.3\n2,0,-1,0.3\n";
    return true;
  }();
  (void)done;
}

/// False when the input would build a grid too large for fuzzing, read a device, or run
/// MRPT's reactive navigator (seconds per input); those inputs are skipped.
bool affordable(const mrpt::config::CConfigFileMemory& cfg, const std::string& text) {
  for (const char* bad : {"/dev", "/proc", "/sys", "mrpt_nav"})
    if (text.find(bad) != std::string::npos) return false;
  for (const char* s : {"world.collision", "world.visibility"}) {
    const double res = cfg.read_double(s, "resolution", 0.1);
    if (!(res >= 0.05)) return false;
    if (cfg.read_string(s, "region", "map") == "box") {
      double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
      std::sscanf(cfg.read_string(s, "region_min", "0 0 0").c_str(), "%lf %lf %lf", &lo[0], &lo[1],
                  &lo[2]);
      std::sscanf(cfg.read_string(s, "region_max", "0 0 0").c_str(), "%lf %lf %lf", &hi[0], &hi[1],
                  &hi[2]);
      double cells = 1;
      for (int a = 0; a < 3; ++a) cells *= std::abs(hi[a] - lo[a]) / res + 2;
      if (!(cells <= kMaxCells)) return false;
    }
  }
  // A primitive world of the input's own (an [include]d or named file) may be large too.
  return cfg.read_string("world", "path", "world.ini") == "world.ini";
}

}  // namespace

int iniLoader(const std::uint8_t* data, std::size_t size) {
  writeFixtures();
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string path = writeScratch("scenario.ini", data, size);
  try {
    mrpt::config::CConfigFileMemory cfg;
    loadLayeredIni(path, cfg);
    if (!affordable(cfg, text)) return 0;
    const Scenario sc = loadScenario(path);
    if (sc.collision->empty() || sc.visibility->empty() || sc.target.empty())
      throw std::logic_error("ini: scenario loaded without fields or target");
  } catch (const std::runtime_error& e) {
    noteRejected("ini", e);
  }
  return 0;
}

}  // namespace cinechaser::fuzz

CINECHASER_FUZZ_ENTRY(iniLoader)
