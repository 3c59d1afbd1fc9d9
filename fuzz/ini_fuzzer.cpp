// Fuzz target: the scenario INI loader (loadLayeredIni with [include], overrides-free
// loadScenario: every section, key and value, the world and the target motion).
#include <cinechaser/simulation/Scenario.h>

#include <fstream>
#include <string>
#include <vector>

#include "FuzzTargets.h"

namespace cinechaser::fuzz {
namespace {

// Each grid the input asks for is built under this memory budget (the product's own check,
// [world.*] max_memory_gb, overridden after the input's value): large grids are exercised up to
// the check, not skipped.
const std::vector<std::string> kMemoryCap = {"world.collision.max_memory_gb=0.05",
                                             "world.visibility.max_memory_gb=0.05"};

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

/// False when the input would read a device, run MRPT's reactive navigator (seconds per input)
/// or name a world file of its own (which may be large to load); those inputs are skipped.
bool affordable(const mrpt::config::CConfigFileMemory& cfg, const std::string& text) {
  for (const char* bad : {"/dev", "/proc", "/sys", "mrpt_nav"})
    if (text.find(bad) != std::string::npos) return false;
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
    const Scenario sc = loadScenario(path, kMemoryCap);
    if (sc.collision->empty() || sc.visibility->empty() || sc.target.empty())
      throw std::logic_error("ini: scenario loaded without fields or target");
  } catch (const std::runtime_error& e) {
    noteRejected("ini", e);
  }
  return 0;
}

}  // namespace cinechaser::fuzz

CINECHASER_FUZZ_ENTRY(iniLoader)
