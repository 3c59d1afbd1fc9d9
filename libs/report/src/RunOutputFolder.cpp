#include <cinechaser/report/RunOutputFolder.h>
#include <cinechaser/report/RunOutputs.h>
#include <cinechaser/report/RunRawlog.h>

#include <algorithm>
#include <filesystem>
#include <stdexcept>
#include <system_error>

namespace cinechaser {

std::vector<std::string> writeRunOutputFolder(const std::string& dir, const RunRecord& run,
                                              const OccupancyGrid* grid,
                                              const FigureOptions& figures) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create output folder '" + dir + "': " + ec.message());
  const auto path = [&](const char* name) { return (std::filesystem::path(dir) / name).string(); };
  std::vector<std::string> written;
  const RunMetrics m = computeMetrics(run);
  const RunVerdict verdict = computeVerdict(run, m);
  writeMetricsJson(written.emplace_back(path(kMetricsJsonFile)), m, run.name, &verdict);
  writeMetricsCsv(written.emplace_back(path(kMetricsCsvFile)), m, run.name, &verdict);
  writeMetricsMarkdown(written.emplace_back(path(kMetricsMarkdownFile)), m, run.name, &verdict);
  writeSamplesCsv(written.emplace_back(path(kSamplesCsvFile)), run);
  writeReplansCsv(written.emplace_back(path(kReplansCsvFile)), run);
  writeRunRawlog(written.emplace_back(path(kRunRawlogFile)), run);
  const bool drawable = !run.samples.empty() || !run.via_points.empty() ||
                        (grid != nullptr && !grid->geometry().empty());
  if (drawable) {
    writePng(written.emplace_back(path(kTopDownPngFile)),
             renderTopDownFigure(run, grid, figures, run.name + ": top-down view").image);
  }
  if (!run.samples.empty()) {
    writePng(
        written.emplace_back(path(kTimePlotsPngFile)),
        renderTimePlots(run, figures, run.name + ": target clearance, visibility, distance").image);
  }
  if (run.online_map && !run.samples.empty()) {
    std::vector<double> z;
    for (const auto& s : run.samples) z.push_back(s.chaser.z);
    std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
    const GridGeometry& g = run.online_map->geometry();
    const double zc =
        std::clamp(z[z.size() / 2], g.min.z + 0.5 * g.resolution, g.max().z - 0.5 * g.resolution);
    writePng(written.emplace_back(path(kKnownSpacePngFile)),
             renderKnownSpaceFigure(*run.online_map, zc, &run, figures,
                                    run.name + ": online map (known and unknown space)")
                 .image);
  }
  return written;
}

}  // namespace cinechaser
