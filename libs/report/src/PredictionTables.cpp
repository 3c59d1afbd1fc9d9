#include <cinechaser/io/TextFormat.h>
#include <cinechaser/report/PredictionTables.h>

#include <sstream>

namespace cinechaser {
using textformat::formatFixed;

std::string predictionMarkdown(const PredictionEvaluation& e) {
  std::ostringstream os;
  os << "| horizon [s] | subset | cases | ADE pred [m] | ADE CV [m] | FDE pred [m] | FDE CV [m] |\n"
        "|---:|---|---:|---:|---:|---:|---:|\n";
  for (const auto& r : e.rows)
    os << "| " << formatFixed(r.horizon, 0) << " | " << r.subset << " | " << r.cases << " | "
       << formatFixed(r.ade, 3) << " | " << formatFixed(r.ade_cv, 3) << " | "
       << formatFixed(r.fde, 3) << " | " << formatFixed(r.fde_cv, 3) << " |\n";
  return os.str();
}

std::string predictionCsv(const PredictionEvaluation& e) {
  std::ostringstream os;
  os << "horizon_s,subset,cases,ade_m,ade_cv_m,fde_m,fde_cv_m\n";
  for (const auto& r : e.rows)
    os << formatFixed(r.horizon, 1) << "," << r.subset << "," << r.cases << ","
       << formatFixed(r.ade, 4) << "," << formatFixed(r.ade_cv, 4) << "," << formatFixed(r.fde, 4)
       << "," << formatFixed(r.fde_cv, 4) << "\n";
  return os.str();
}

std::string predictionSummaryMarkdown(const std::vector<PredictionSummaryRow>& runs) {
  std::ostringstream os;
  os << "| run | horizon [s] | cases | ADE pred [m] | ADE CV [m] | FDE pred [m] | FDE CV [m] |\n"
        "|---|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& run : runs) {
    if (!run.evaluation) {
      os << "| " << run.run << " | | | " << run.note << " | | | |\n";
      continue;
    }
    for (const auto& r : run.evaluation->rows)
      if (r.subset == "all")
        os << "| " << run.run << " | " << formatFixed(r.horizon, 0) << " | " << r.cases << " | "
           << formatFixed(r.ade, 3) << " | " << formatFixed(r.ade_cv, 3) << " | "
           << formatFixed(r.fde, 3) << " | " << formatFixed(r.fde_cv, 3) << " |\n";
  }
  return os.str();
}

std::string predictionSummaryCsv(const std::vector<PredictionSummaryRow>& runs) {
  std::ostringstream os;
  os << "run,horizon_s,cases,ade_m,ade_cv_m,fde_m,fde_cv_m\n";
  for (const auto& run : runs) {
    if (!run.evaluation) continue;
    for (const auto& r : run.evaluation->rows)
      if (r.subset == "all")
        os << run.run << "," << formatFixed(r.horizon, 1) << "," << r.cases << ","
           << formatFixed(r.ade, 4) << "," << formatFixed(r.ade_cv, 4) << ","
           << formatFixed(r.fde, 4) << "," << formatFixed(r.fde_cv, 4) << "\n";
  }
  return os.str();
}

}  // namespace cinechaser
