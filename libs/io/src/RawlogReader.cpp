#include <cinechaser/io/InputFileError.h>
#include <cinechaser/io/RawlogReader.h>
#include <mrpt/maps/registerAllClasses.h>
#include <mrpt/obs/registerAllClasses.h>
#include <mrpt/serialization/CArchive.h>

#include <algorithm>
#include <mutex>
#include <new>
#include <sstream>

#include <cinechaser/io/AllocationBudget.h>
#include "GzReadStream.h"

namespace cinechaser {
namespace {

void registerClassesOnce() {
  static std::once_flag once;
  std::call_once(once, [] {
    mrpt::obs::registerAllClasses_mrpt_obs();
    mrpt::maps::registerAllClasses_mrpt_maps();
  });
}

/// At most 200 characters, bytes outside printable ASCII shown as '?' (garbage class names).
std::string printable(std::string s) {
  if (s.size() > 200) s = s.substr(0, 200) + "...";
  for (char& c : s) {
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) c = '?';
  }
  return s;
}

/// The "Message:" lines of an MRPT exception text (the rest is a call trace), else its
/// first line.
std::string exceptionMessage(const std::string& s) {
  std::string out;
  std::size_t pos = 0;
  while ((pos = s.find("Message:", pos)) != std::string::npos) {
    pos += 8;
    const auto end = s.find_first_of("\r\n", pos);
    const auto b = s.find_first_not_of(' ', pos);
    if (b != std::string::npos && b < end) out += (out.empty() ? "" : "; ") + s.substr(b, end - b);
    pos = end == std::string::npos ? s.size() : end;
  }
  if (!out.empty()) return printable(out);
  const auto start = s.find_first_not_of("\r\n ");
  if (start == std::string::npos) return "unknown error";
  const auto end = s.find_first_of("\r\n", start);
  return printable(s.substr(start, end == std::string::npos ? std::string::npos : end - start));
}

/// "1.23 GB"-style size of a byte count (decimal units).
std::string formatBytes(double bytes) {
  std::ostringstream os;
  os.precision(3);
  if (bytes >= 1e9)
    os << bytes / 1e9 << " GB";
  else if (bytes >= 1e6)
    os << bytes / 1e6 << " MB";
  else
    os << bytes << " bytes";
  return os.str();
}

}  // namespace

std::size_t RawlogReader::objectMemoryLimit(std::uint64_t bytes_left) {
  const double by_size =
      static_cast<double>(kObjectMemoryFloor) +
      static_cast<double>(kObjectMemoryPerByte) * static_cast<double>(bytes_left);
  return static_cast<std::size_t>(std::min(by_size, static_cast<double>(kObjectMemoryMax)));
}

struct RawlogReader::Impl {
  explicit Impl(const std::string& path) : stream(path), archive(stream) {}
  GzReadStream stream;
  mrpt::serialization::CArchiveStreamBase<GzReadStream> archive;
};

RawlogReader::RawlogReader(const std::string& path) : path_(path) {
  registerClassesOnce();
  impl_ = std::make_unique<Impl>(path);
  if (impl_->stream.getTotalBytesCount() == 0) throw InputFileError(path, "empty file");
}

RawlogReader::~RawlogReader() = default;

bool RawlogReader::next(Entry& e) {
  e = Entry{};
  auto& stream = impl_->stream;
  for (;;) {
    if (stream.atEnd()) {
      if (!stream.error().empty())
        throw InputFileError::atEntry(path_, objects_, "damaged gzip stream: " + stream.error());
      if (e.actions) {  // MRPT's own datasets end so; getActionObservationPair... drops it too
        ++skipped_;
        e = Entry{};
      }
      return false;
    }
    const std::size_t index = objects_;
    mrpt::serialization::CSerializable::Ptr obj;
    // MRPT sizes strings and vectors from the file's length and count fields before it reads
    // their contents: the object's allocations are capped by the bytes the file has left.
    const std::uint64_t left = stream.bytesLeftBound();
    std::size_t refused = 0, limit = 0;
    try {
      AllocationBudget budget(objectMemoryLimit(left));
      limit = budget.limit();
      try {
        obj = impl_->archive.ReadObject();
      } catch (...) {
        refused = budget.refused();
        throw;
      }
    } catch (const std::bad_alloc&) {
      std::string why = refused > 0
                            ? "the object asks for " + formatBytes(static_cast<double>(refused)) +
                                  " at once or in total, more than the " +
                                  formatBytes(static_cast<double>(limit)) +
                                  " an object may take with at most " +
                                  formatBytes(static_cast<double>(left)) +
                                  " left in the file (a damaged length or count field?)"
                            : "the object asks for more memory than the process may use "
                              "(a damaged length or count field?)";
      throw InputFileError::atEntry(path_, index, why);
    } catch (const std::exception& ex) {
      std::string why = stream.error().empty() ? exceptionMessage(ex.what())
                                               : "damaged gzip stream: " + stream.error();
      if (stream.atEnd() && stream.error().empty()) why = "truncated object (" + why + ")";
      if (index == 0) why += "; is this an MRPT rawlog?";
      throw InputFileError::atEntry(path_, index, why);
    }
    ++objects_;
    if (!obj) {
      ++skipped_;
      continue;
    }
    if (!e.actions) {
      if (IS_DERIVED(*obj, mrpt::obs::CObservation)) {
        e.index = index;
        e.observation = std::dynamic_pointer_cast<mrpt::obs::CObservation>(obj);
        return true;
      }
      if (IS_CLASS(*obj, mrpt::obs::CActionCollection)) {
        e.index = index;
        e.actions = std::dynamic_pointer_cast<mrpt::obs::CActionCollection>(obj);
        continue;
      }
      if (IS_CLASS(*obj, mrpt::obs::CSensoryFrame)) {  // a frame without an action before it
        e.index = index;
        e.frame = std::dynamic_pointer_cast<mrpt::obs::CSensoryFrame>(obj);
        return true;
      }
    } else if (IS_CLASS(*obj, mrpt::obs::CSensoryFrame)) {
      e.frame = std::dynamic_pointer_cast<mrpt::obs::CSensoryFrame>(obj);
      return true;
    }
    ++skipped_;
  }
}

}  // namespace cinechaser
