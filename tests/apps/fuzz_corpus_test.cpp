// Replays the libFuzzer targets of fuzz/ over their committed seed corpus and every crash
// found so far (fuzz/regressions/<target>/): each input must be loaded or rejected with the
// loader's documented error. Under scripts/sanitize this runs with ASan and UBSan.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "FuzzTargets.h"

namespace cinechaser::fuzz {
namespace {

namespace fs = std::filesystem;
using Target = int (*)(const std::uint8_t*, std::size_t);

struct Case {
  const char* name;
  Target target;
};

class FuzzCorpus : public ::testing::TestWithParam<Case> {};

std::vector<fs::path> inputs(const fs::path& dir) {
  std::vector<fs::path> out;
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file() && e.path().filename().string().front() != '.')
        out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

TEST_P(FuzzCorpus, EveryInputIsLoadedOrRejectedWithItsError) {
  const fs::path root = fs::path(CINECHASER_SOURCE_DIR) / "fuzz";
  const auto seeds = inputs(root / "corpus" / GetParam().name);
  ASSERT_GE(seeds.size(), 3u) << "seed corpus missing: " << (root / "corpus" / GetParam().name);
  auto all = seeds;
  for (const auto& p : inputs(root / "regressions" / GetParam().name)) all.push_back(p);
  for (const auto& p : all) {
    std::ifstream f(p, std::ios::binary);
    const std::vector<std::uint8_t> data((std::istreambuf_iterator<char>(f)),
                                         std::istreambuf_iterator<char>());
    EXPECT_NO_THROW(GetParam().target(data.data(), data.size())) << p;
  }
}

INSTANTIATE_TEST_SUITE_P(Fuzz, FuzzCorpus,
                         ::testing::Values(Case{"ini", &iniLoader}, Case{"octomap", &octomapLoader},
                                           Case{"rawlog", &rawlogReader}, Case{"csv", &csvReader}),
                         [](const ::testing::TestParamInfo<Case>& c) {
                           return std::string(c.param.name);
                         });

}  // namespace
}  // namespace cinechaser::fuzz
