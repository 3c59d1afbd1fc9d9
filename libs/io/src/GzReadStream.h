#pragma once
// A read-only mrpt::io::CStream over zlib's gzFile (gzip or plain files) that, unlike
// mrpt::io::CFileGZInputStream, can look ahead one byte and reports zlib's errors: a
// truncated gzip stream otherwise reads exactly like a clean end of file.
#include <mrpt/io/CStream.h>

#include <cstdint>
#include <string>

namespace cinechaser {

class GzReadStream : public mrpt::io::CStream {
 public:
  /// Throws InputFileError if the file cannot be opened.
  explicit GzReadStream(const std::string& path);
  ~GzReadStream() override;
  GzReadStream(const GzReadStream&) = delete;
  GzReadStream& operator=(const GzReadStream&) = delete;

  size_t Read(void* buffer, size_t count) override;
  size_t Write(const void* buffer, size_t count) override;
  uint64_t Seek(int64_t offset, CStream::TSeekOrigin origin) override;
  /// Size of the file on disk (compressed size for gzip files).
  uint64_t getTotalBytesCount() const override { return file_size_; }
  /// Uncompressed bytes consumed.
  uint64_t getPosition() const override { return position_; }
  std::string getStreamDescription() const override { return "gzip file '" + path_ + "'"; }

  /// True when no further byte can be read (clean end or error; see error()).
  bool atEnd();
  /// An upper bound on the uncompressed bytes not yet read: exact for a plain file, and for a
  /// gzip file the most its compressed size can inflate to (deflate's limit of 1032:1).
  uint64_t bytesLeftBound();
  /// zlib's error text when the stream is damaged (e.g. "unexpected end of file"), else "".
  const std::string& error() const { return error_; }

 private:
  std::size_t readRaw(unsigned char* out, std::size_t count);
  void* file_ = nullptr;  // gzFile
  std::string path_;
  std::string error_;
  uint64_t file_size_ = 0;
  uint64_t position_ = 0;
  int peek_ = -1;  // look-ahead byte, -1 when none
};

}  // namespace cinechaser
