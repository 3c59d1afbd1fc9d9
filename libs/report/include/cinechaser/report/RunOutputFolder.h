#pragma once
// Everything a run writes, into one folder, each file atomically.
#include <cinechaser/report/Figures.h>
#include <cinechaser/simulation/RunRecord.h>
#include <cinechaser/world/OccupancyGrid.h>

#include <string>
#include <vector>

namespace cinechaser {

/// File names written by writeRunOutputFolder.
inline constexpr const char* kMetricsJsonFile = "metrics.json";
inline constexpr const char* kMetricsCsvFile = "metrics.csv";
inline constexpr const char* kMetricsMarkdownFile = "metrics.md";
inline constexpr const char* kSamplesCsvFile = "samples.csv";
inline constexpr const char* kReplansCsvFile = "replans.csv";
inline constexpr const char* kRunRawlogFile = "run.rawlog";
inline constexpr const char* kTopDownPngFile = "topdown.png";
inline constexpr const char* kTimePlotsPngFile = "timeplots.png";
/// [mapping] mode = online: the online map's known and unknown space at the end, a top-down
/// slice at the chaser's median height.
inline constexpr const char* kKnownSpacePngFile = "known_space.png";

/// Creates `dir` (with parents) and writes the files above for `run` (metrics computed with
/// computeMetrics, verdict with computeVerdict). `grid` may be null (no obstacles in the top-down
/// figure). The time plots are skipped for a run without samples, the top-down figure when there is
/// nothing to draw. Returns the paths written, in the order above. Throws std::runtime_error on a
/// write failure (files written before it stay complete).
std::vector<std::string> writeRunOutputFolder(const std::string& dir, const RunRecord& run,
                                              const OccupancyGrid* grid,
                                              const FigureOptions& figures);

}  // namespace cinechaser
