#pragma once
// The summary of a suite of runs, shaped like Table I of the paper: one column per run,
// one row per quantity.
#include <cinechaser/simulation/RunRecord.h>

#include <string>
#include <utility>
#include <vector>

namespace cinechaser {

/// One column of the summary: a run, its metrics and the parameters that tell it apart.
struct SummaryColumn {
  std::string run;  ///< column header, e.g. "A"
  RunMetrics metrics;
  /// (row name, value) shown between the target speed and the metrics, e.g. {"w_v", "5"}.
  std::vector<std::pair<std::string, std::string>> parameters;
  std::string verdict;  ///< the run's verdict ("ok", "degraded", "failed"; empty: not given)
};

/// A summary table. Rows, in order: "run", "target speed [m/s]", one row per parameter name
/// (in order of first appearance over the columns; "" where a column lacks it),
/// "mean ψ [m]", "occlusion [s]", "flight distance [m]", "out of FOV [s]", "collisions",
/// "min clearance [m]", "replan median [ms]", "replan max [ms]", "fallbacks", then "map update
/// median / p95 [ms]", "map update + replan median / p95 / p99 / max [ms], wall" and "..., CPU"
/// (per control cycle that had a scan; CPU: thread CPU time) and "envelope seen [%]" when a
/// column mapped online (map_scans > 0), and "verdict" when a column gives one.
class SummaryTable {
 public:
  explicit SummaryTable(std::vector<SummaryColumn> columns);

  /// Row names (first column of the table).
  std::vector<std::string> rowNames() const;
  /// The cell text of row `r`, column `c` (0-based over the runs), as printed.
  std::string cell(std::size_t r, std::size_t c) const;
  std::size_t rows() const { return rows_.size(); }
  std::size_t columns() const { return columns_.size(); }

  /// "| run | A | B |\n|---|---:|---:|\n| target speed [m/s] | 0.36 | ..." (GitHub Markdown).
  std::string markdown() const;
  /// The same shape as CSV: first column the quantity (quoted when needed), one column per run.
  std::string csv() const;

 private:
  struct Row {
    std::string name;
    std::vector<std::string> cells;
  };
  std::vector<SummaryColumn> columns_;
  std::vector<Row> rows_;
};

/// The online map's figures of a run as the apps print them, two lines each starting with
/// `indent`: scans, map update per scan, envelope seen; map update + replan per control cycle
/// with a scan, wall and thread CPU. "" when the run made no scan.
std::string onlineMapText(const RunMetrics& m, const std::string& indent);

/// Writes table.markdown() to `markdown_path` and table.csv() to `csv_path`, each atomically.
void writeSummaryTable(const SummaryTable& table, const std::string& markdown_path,
                       const std::string& csv_path);

}  // namespace cinechaser
