#pragma once
// Text outputs of one run: metrics.json, metrics.csv, metrics.md, samples.csv, replans.csv.
// The `...Text` functions return the file contents; the `write...` functions write them with
// writeFileAtomic (a file is complete or absent). Formats are described in doc/io.md.
#include <cinechaser/simulation/RunRecord.h>
#include <cinechaser/simulation/RunVerdict.h>

#include <string>

namespace cinechaser {

/// metrics.json: one object with the keys of RunMetrics (target_mean_speed_mps, ...,
/// timing_ms {prediction, preplanning, smoothing, total} x {median, p95, max},
/// sim_duration_s) plus "run" (the name). Numbers use the shortest round-trip form;
/// NaN and +-Inf (e.g. min_clearance_m of a run without samples) are written as null.
/// With a verdict, also "verdict" ("ok" | "degraded" | "failed") and "verdict_reasons" (an
/// array of sentences, empty for ok), right after "run".
std::string metricsJsonText(const RunMetrics& m, const std::string& run_name,
                            const RunVerdict* verdict = nullptr);
void writeMetricsJson(const std::string& path, const RunMetrics& m, const std::string& run_name,
                      const RunVerdict* verdict = nullptr);

/// metrics.csv: a header row of the flattened JSON keys (timing as timing_ms_total_median
/// etc.) and one row of values; non-finite values as "nan"/"inf". With a verdict, the columns
/// "verdict" and "verdict_reasons" (the reasons joined by "; ", quoted as needed) follow "run".
std::string metricsCsvText(const RunMetrics& m, const std::string& run_name,
                           const RunVerdict* verdict = nullptr);
void writeMetricsCsv(const std::string& path, const RunMetrics& m, const std::string& run_name,
                     const RunVerdict* verdict = nullptr);

/// metrics.md: a Markdown table "| metric | value | unit |", after a "Verdict: ..." line when
/// a verdict is given.
std::string metricsMarkdownText(const RunMetrics& m, const std::string& run_name,
                                const RunVerdict* verdict = nullptr);
void writeMetricsMarkdown(const std::string& path, const RunMetrics& m, const std::string& run_name,
                          const RunVerdict* verdict = nullptr);

/// samples.csv: one row per RunSample (columns named like its fields, points as _x/_y/_z,
/// booleans as 0/1).
std::string samplesCsvText(const RunRecord& run);
void writeSamplesCsv(const std::string& path, const RunRecord& run);

/// replans.csv: one row per ReplanRecord (status quoted when needed; the sampled plan,
/// viewpoints and prediction given as point counts).
std::string replansCsvText(const RunRecord& run);
void writeReplansCsv(const std::string& path, const RunRecord& run);

}  // namespace cinechaser
