#pragma once
// Tables of the predictor's accuracy (ADE/FDE against a constant-velocity forecast).
#include <cinechaser/prediction/PredictionEvaluation.h>

#include <optional>
#include <string>
#include <vector>

namespace cinechaser {

/// File names of a run's prediction tables.
inline constexpr const char* kPredictionMarkdownFile = "prediction.md";
inline constexpr const char* kPredictionCsvFile = "prediction.csv";

/// The prediction horizons [s] of the ADE/FDE evaluation.
inline const std::vector<double> kPredictionHorizons = {1.0, 2.0, 4.0};

/// Markdown table of an ADE/FDE evaluation: horizon, subset, cases, ADE/FDE predictor vs CV.
std::string predictionMarkdown(const PredictionEvaluation& e);
/// The same as CSV (header "horizon_s,subset,cases,ade_m,ade_cv_m,fde_m,fde_cv_m").
std::string predictionCsv(const PredictionEvaluation& e);

/// One run's evaluation in a summary: its name, and the evaluation or why there is none.
struct PredictionSummaryRow {
  std::string run;
  std::optional<PredictionEvaluation> evaluation;
  std::string note;
};

/// The rows of subset "all" of several runs, one row per run and horizon:
/// Markdown "| run | horizon [s] | cases | ADE pred [m] | ADE CV [m] | FDE pred [m] | FDE CV [m] |"
/// (runs without an evaluation get one row with their note) and the same as CSV.
std::string predictionSummaryMarkdown(const std::vector<PredictionSummaryRow>& runs);
std::string predictionSummaryCsv(const std::vector<PredictionSummaryRow>& runs);

}  // namespace cinechaser
