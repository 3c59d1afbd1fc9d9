#pragma once
// Sequential reader of MRPT rawlogs (gzip-compressed or plain), in either the
// observations format or the actions/sensory-frames format, that tells a real end of file
// from a truncated, corrupt or unreadable one.
#include <mrpt/obs/CActionCollection.h>
#include <mrpt/obs/CObservation.h>
#include <mrpt/obs/CSensoryFrame.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

namespace cinechaser {

/// Reads entries with the rules of CRawlog::getActionObservationPairOrObservation (an
/// observation alone, or an action collection followed by its sensory frame; other objects
/// are skipped), but on a failure throws InputFileError::atEntry naming the index of the
/// object that could not be read and the reason (unregistered class, truncated or corrupt
/// gzip stream, truncated object) instead of printing and returning false. All MRPT classes
/// of mrpt-obs and mrpt-maps (e.g. CObservationPointCloud) are registered on construction.
///
/// Untrusted files: while one object is deserialised, the heap memory it may request through
/// operator new is capped by objectMemoryLimit() of the bytes the file has left, so a damaged
/// length or count field (which MRPT would allocate before reading) is an InputFileError
/// naming the entry and the size asked, not gigabytes of memory or std::bad_alloc.
class RawlogReader {
 public:
  /// [B] allocation allowance of any object, whatever the file holds
  static constexpr std::size_t kObjectMemoryFloor = std::size_t{16} << 20;
  /// allowance per byte left in the file (an object takes a few times its serialized size; an
  /// octree's nodes up to some twenty times)
  static constexpr std::size_t kObjectMemoryPerByte = 64;
  /// [B] most any one object may request (the default memory budget, max_memory_gb = 4)
  static constexpr std::size_t kObjectMemoryMax = std::size_t{4'000'000'000};
  /// [B] the heap memory one object may request when at most `bytes_left` (uncompressed)
  /// bytes are left in the file: min(floor + per_byte · bytes_left, max).
  static std::size_t objectMemoryLimit(std::uint64_t bytes_left);

  /// One rawlog entry: either `observation`, or `actions` (possibly null) and `frame`.
  struct Entry {
    std::size_t index = 0;                      ///< 0-based index of the entry's first object
    mrpt::obs::CObservation::Ptr observation;   ///< observations format
    mrpt::obs::CActionCollection::Ptr actions;  ///< actions/sensory-frames format
    mrpt::obs::CSensoryFrame::Ptr frame;        ///< actions/sensory-frames format
  };

  /// Throws InputFileError if the file is missing, empty or cannot be opened.
  explicit RawlogReader(const std::string& path);
  ~RawlogReader();
  RawlogReader(const RawlogReader&) = delete;
  RawlogReader& operator=(const RawlogReader&) = delete;

  /// Reads the next entry into `e`. Returns false at a clean end of file (no bytes left
  /// and the gzip stream intact); throws InputFileError on any other failure. A final action
  /// collection without its sensory frame (many MRPT datasets end so) is dropped and counted
  /// in objectsSkipped(), as CRawlog::getActionObservationPairOrObservation drops it.
  bool next(Entry& e);

  const std::string& path() const { return path_; }
  /// Serialized objects consumed so far (entries plus skipped objects).
  std::size_t objectsRead() const { return objects_; }
  /// Objects skipped: neither observations, actions nor frames, or a final unpaired action.
  std::size_t objectsSkipped() const { return skipped_; }

 private:
  struct Impl;
  std::string path_;
  std::unique_ptr<Impl> impl_;
  std::size_t objects_ = 0;
  std::size_t skipped_ = 0;
};

}  // namespace cinechaser
