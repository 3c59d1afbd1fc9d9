#pragma once
// The video's frames as baseline JPEG images (the Motion-JPEG of the AVI).
#include <opencv2/core.hpp>

#include <cstddef>
#include <memory>
#include <utility>

namespace cinechaser {

/// Encodes BGR images as baseline JPEG by libjpeg (the library OpenCV's own JPEG codec calls),
/// at quality 90 with YCbCr 4:2:0 as libjpeg's defaults choose, keeping one compressor for every
/// frame. The colour conversion and the chroma's 2 x 2 averaging are done here, in one pass over
/// the image's planes, and handed to libjpeg as raw data (libjpeg's own per-row conversion costs
/// more than the rest of the encoding's preparation together).
class JpegFrameEncoder {
 public:
  static constexpr int kQuality = 90;  ///< [-] libjpeg quality, the same for every frame

  JpegFrameEncoder();
  ~JpegFrameEncoder();
  JpegFrameEncoder(const JpegFrameEncoder&) = delete;
  JpegFrameEncoder& operator=(const JpegFrameEncoder&) = delete;

  /// Encodes a CV_8UC3 BGR image of any size; the bytes stay valid until the next call. Throws
  /// std::invalid_argument for an empty image or another type, std::runtime_error naming
  /// libjpeg's message when it fails.
  std::pair<const unsigned char*, std::size_t> encode(const cv::Mat& bgr);

 private:
  struct Impl;  // libjpeg's compressor and the planes handed to it
  std::unique_ptr<Impl> impl_;
};

}  // namespace cinechaser
