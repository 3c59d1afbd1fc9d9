#include <cinechaser/core/Time.h>
#include <cinechaser/io/RawlogReader.h>
#include <cinechaser/io/TrajectoryFiles.h>
#include <mrpt/obs/CObservationRobotPose.h>
#include <mrpt/poses/CPose3DInterpolator.h>

#include <sys/stat.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <set>

#include <cinechaser/io/TextFormat.h>

namespace cinechaser {
namespace {

using textformat::trim;

void requireReadableNonEmpty(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw InputFileError(path, std::string("cannot open: ") + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw InputFileError(path, "not a regular file");
  if (st.st_size == 0) throw InputFileError(path, "empty file");
}

bool endsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

/// Appends p after checking finiteness and strictly increasing time; `where` builds the error.
template <typename MakeError>
void appendChecked(TimedPoints& out, double t, const mrpt::math::TPoint3D& p, MakeError&& error) {
  if (!std::isfinite(t) || !isFinite(p)) throw error("non-finite time or position");
  const Timestamp stamp = timestampFromSeconds(t);
  if (!out.empty() && !(stamp > out.back().stamp)) {
    throw error("time " + textformat::formatDouble(t) + " s is not after the previous time " +
                textformat::formatDouble(mrpt::Clock::toDouble(out.back().stamp)) +
                " s (times must be sorted and unique)");
  }
  out.push_back({stamp, p});
}

}  // namespace

TimedPoints readTrajectoryCsv(const std::string& path) {
  requireReadableNonEmpty(path);
  std::ifstream in(path);
  if (!in) throw InputFileError(path, std::string("cannot open: ") + std::strerror(errno));

  static const std::array<const char*, 4> kColumns = {"t", "x", "y", "z"};
  std::array<std::size_t, 4> col{};
  std::size_t n_fields = 0;
  bool have_header = false;
  TimedPoints out;
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line_no == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // UTF-8 BOM
    const std::string stripped = trim(line);
    if (stripped.empty() || stripped[0] == '#') continue;
    auto split = textformat::splitCsvLine(line);
    if (!split) throw InputFileError::atLine(path, line_no, "unterminated quoted field");
    std::vector<std::string>& fields = *split;
    for (auto& f : fields) f = trim(f);

    if (!have_header) {
      std::map<std::string, std::size_t> index;
      for (std::size_t i = 0; i < fields.size(); ++i) {
        if (!index.emplace(fields[i], i).second)
          throw InputFileError::atLine(path, line_no,
                                       "duplicate column '" + fields[i] + "' in header");
      }
      for (std::size_t c = 0; c < kColumns.size(); ++c) {
        const auto it = index.find(kColumns[c]);
        if (it == index.end()) {
          throw InputFileError::atLine(path, line_no,
                                       std::string("missing column '") + kColumns[c] +
                                           "' (the header must name t,x,y,z; found '" + stripped +
                                           "')");
        }
        col[c] = it->second;
      }
      n_fields = fields.size();
      have_header = true;
      continue;
    }

    if (fields.size() != n_fields) {
      throw InputFileError::atLine(
          path, line_no,
          std::to_string(fields.size()) + " fields, the header has " + std::to_string(n_fields));
    }
    std::array<double, 4> v{};
    for (std::size_t c = 0; c < kColumns.size(); ++c) {
      const std::string& text = fields[col[c]];
      if (text.empty())
        throw InputFileError::atLine(path, line_no,
                                     std::string("empty field '") + kColumns[c] + "'");
      char* end = nullptr;
      errno = 0;
      v[c] = std::strtod(text.c_str(), &end);
      if (end != text.c_str() + text.size()) {
        throw InputFileError::atLine(
            path, line_no,
            std::string("column '") + kColumns[c] + "': '" + text + "' is not a number");
      }
      if (!std::isfinite(v[c])) {
        throw InputFileError::atLine(
            path, line_no,
            std::string("column '") + kColumns[c] + "': '" + text + "' is not a finite number");
      }
    }
    appendChecked(out, v[0], {v[1], v[2], v[3]}, [&](const std::string& what) {
      return InputFileError::atLine(path, line_no, what);
    });
  }
  if (in.bad()) throw InputFileError(path, "read error");
  if (!have_header) throw InputFileError(path, "no header row (expected t,x,y,z)");
  if (out.empty()) throw InputFileError(path, "no data rows after the header");
  return out;
}

TimedPoints readTrajectoryPoseInterpolator(const std::string& path) {
  requireReadableNonEmpty(path);
  mrpt::poses::CPose3DInterpolator interp;
  bool ok = false;
  try {
    ok = interp.loadFromTextFile(path);
  } catch (const std::exception& ex) {
    throw InputFileError(path,
                         "not a CPose3DInterpolator text file (expected 7 columns "
                         "'t x y z yaw pitch roll'): " +
                             std::string(ex.what()).substr(0, 200));
  }
  if (!ok || interp.empty()) {
    throw InputFileError(path,
                         "not a CPose3DInterpolator text file (expected rows of 7 numbers "
                         "'t x y z yaw pitch roll')");
  }
  TimedPoints out;
  out.reserve(interp.size());
  std::size_t row = 0;
  for (const auto& [stamp, pose] : interp) {
    ++row;
    const double t = mrpt::Clock::toDouble(stamp);
    const bool angles_ok =
        std::isfinite(pose.yaw) && std::isfinite(pose.pitch) && std::isfinite(pose.roll);
    if (!angles_ok)
      throw InputFileError(path, "pose " + std::to_string(row) + " has non-finite angles");
    appendChecked(out, t, pose.translation(), [&](const std::string& what) {
      return InputFileError(path, "pose " + std::to_string(row) + " (in time order): " + what);
    });
  }
  return out;
}

TimedPoints readTrajectoryRawlog(const std::string& path, const std::string& sensor_label) {
  RawlogReader reader(path);
  TimedPoints out;
  std::set<std::string> labels_seen;
  RawlogReader::Entry e;
  auto consider = [&](const mrpt::obs::CObservation::Ptr& obs, std::size_t entry) {
    const auto pose = std::dynamic_pointer_cast<mrpt::obs::CObservationRobotPose>(obs);
    if (!pose) return;
    labels_seen.insert(pose->sensorLabel);
    if (pose->sensorLabel != sensor_label) return;
    const double t = mrpt::Clock::toDouble(pose->timestamp);
    const auto& m = pose->pose.mean;
    appendChecked(out, t, {m.x(), m.y(), m.z()}, [&](const std::string& what) {
      return InputFileError::atEntry(path, entry, what);
    });
  };
  while (reader.next(e)) {
    if (e.observation) consider(e.observation, e.index);
    if (e.frame) {
      for (const auto& obs : *e.frame) consider(obs, e.index);
    }
  }
  if (out.empty()) {
    std::string found;
    for (const auto& l : labels_seen) found += (found.empty() ? "'" : ", '") + l + "'";
    throw InputFileError(path, "no CObservationRobotPose with sensor label '" + sensor_label +
                                   "' among " + std::to_string(reader.objectsRead()) +
                                   " objects (CObservationRobotPose labels found: " +
                                   (found.empty() ? std::string("none") : found) + ")");
  }
  return out;
}

TimedPoints readTrajectoryFile(const std::string& path, const std::string& rawlog_sensor_label) {
  if (endsWith(path, ".csv") || endsWith(path, ".CSV")) return readTrajectoryCsv(path);
  if (endsWith(path, ".rawlog") || endsWith(path, ".rawlog.gz"))
    return readTrajectoryRawlog(path, rawlog_sensor_label);
  return readTrajectoryPoseInterpolator(path);
}

}  // namespace cinechaser
