#include "GzReadStream.h"

#include <cinechaser/io/InputFileError.h>
#include <zlib.h>

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstring>
#include <stdexcept>

namespace cinechaser {

GzReadStream::GzReadStream(const std::string& path) : path_(path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw InputFileError(path, std::string("cannot open: ") + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw InputFileError(path, "not a regular file");
  file_size_ = static_cast<uint64_t>(st.st_size);
  gzFile f = gzopen(path.c_str(), "rb");
  if (f == nullptr) throw InputFileError(path, std::string("cannot open: ") + std::strerror(errno));
  gzbuffer(f, 1 << 17);
  file_ = f;
}

GzReadStream::~GzReadStream() {
  if (file_ != nullptr) gzclose(static_cast<gzFile>(file_));
}

std::size_t GzReadStream::readRaw(unsigned char* out, std::size_t count) {
  std::size_t got = 0;
  while (got < count && error_.empty()) {
    const unsigned chunk = static_cast<unsigned>(std::min<std::size_t>(count - got, INT_MAX / 2));
    const int n = gzread(static_cast<gzFile>(file_), out + got, chunk);
    if (n > 0) got += static_cast<std::size_t>(n);
    if (n < static_cast<int>(chunk)) {
      int errnum = Z_OK;
      const char* msg = gzerror(static_cast<gzFile>(file_), &errnum);
      if (errnum != Z_OK) error_ = msg != nullptr && *msg ? msg : "zlib error";
      break;
    }
  }
  return got;
}

size_t GzReadStream::Read(void* buffer, size_t count) {
  auto* out = static_cast<unsigned char*>(buffer);
  std::size_t got = 0;
  if (count > 0 && peek_ >= 0) {
    out[0] = static_cast<unsigned char>(peek_);
    peek_ = -1;
    got = 1;
  }
  got += readRaw(out + got, count - got);
  position_ += got;
  return got;
}

bool GzReadStream::atEnd() {
  if (peek_ >= 0) return false;
  unsigned char c = 0;
  if (readRaw(&c, 1) == 0) return true;
  peek_ = c;
  return false;
}

uint64_t GzReadStream::bytesLeftBound() {
  constexpr uint64_t kMaxDeflateRatio = 1032;  // zlib's technical limit for one deflate stream
  const bool plain = gzdirect(static_cast<gzFile>(file_)) != 0;
  const uint64_t total = plain ? file_size_ : file_size_ * kMaxDeflateRatio;
  return total > position_ ? total - position_ : 0;
}

size_t GzReadStream::Write(const void*, size_t) {
  throw std::logic_error("GzReadStream: write to an input stream");
}

uint64_t GzReadStream::Seek(int64_t, CStream::TSeekOrigin) {
  throw std::logic_error("GzReadStream: seek is not supported");
}

}  // namespace cinechaser
