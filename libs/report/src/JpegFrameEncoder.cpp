#include <cinechaser/report/JpegFrameEncoder.h>

#include "VectorClones.h"

#include <jpeglib.h>

#include <algorithm>
#include <csetjmp>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

namespace cinechaser {
namespace {

// JFIF's full-range YCbCr from RGB (ITU-R BT.601 weights), in 16-bit fixed point as libjpeg's
// own conversion (jccolor.c) scales them.
constexpr int kScaleBits = 16;
constexpr std::int32_t fix(double x) {
  return static_cast<std::int32_t>(x * (1 << kScaleBits) + 0.5);
}
constexpr std::int32_t kYR = fix(0.29900), kYG = fix(0.58700), kYB = fix(0.11400);
constexpr std::int32_t kCbR = fix(0.16874), kCbG = fix(0.33126), kCrG = fix(0.41869),
                       kCrB = fix(0.08131);
constexpr std::int32_t kHalf = fix(0.5);

// 16 rows of luma and 8 of chroma make one row of 4:2:0 blocks.
constexpr int kLumaBlockRows = 2 * DCTSIZE;

int roundUp(int x, int m) { return (x + m - 1) / m * m; }

// Two rows of B, G, R planes (the second the first again for an odd height) to their luma and
// to the Cb and Cr of their 2 x 2 means; `sums` are scratch rows of the channels' column sums,
// 2 * ceil(W / 2) long.
CINECHASER_VECTOR_CLONES void convertRowPair(const std::uint8_t* const rows[2][3], int W,
                                             std::uint8_t* y0, std::uint8_t* y1, std::uint8_t* cb,
                                             std::uint8_t* cr, std::int32_t* const sums[3]) {
  std::uint8_t* const luma[2] = {y0, y1};
  for (int r = 0; r < 2; ++r) {
    const std::uint8_t *b = rows[r][0], *g = rows[r][1], *rr = rows[r][2];
    std::uint8_t* y = luma[r];
    for (int u = 0; u < W; ++u)
      y[u] =
          static_cast<std::uint8_t>((kYR * rr[u] + kYG * g[u] + kYB * b[u] + kHalf) >> kScaleBits);
  }
  for (int k = 0; k < 3; ++k) {
    const std::uint8_t *p0 = rows[0][k], *p1 = rows[1][k];
    std::int32_t* s = sums[k];
    for (int u = 0; u < W; ++u) s[u] = p0[u] + p1[u];
    if (W % 2) s[W] = s[W - 1];  // an odd width repeats its last column
  }
  // Cb and Cr of the 2 x 2 means: the weights times the sum of four, scaled by 4 more.
  const std::int32_t *sb = sums[0], *sg = sums[1], *sr = sums[2];
  constexpr int kSumBits = kScaleBits + 2;
  constexpr std::int32_t kOffset = (128 << kSumBits) + (1 << (kSumBits - 1));
  for (int c = 0; c < (W + 1) / 2; ++c) {
    const std::int32_t B = sb[2 * c] + sb[2 * c + 1], G = sg[2 * c] + sg[2 * c + 1],
                       R = sr[2 * c] + sr[2 * c + 1];
    cb[c] = static_cast<std::uint8_t>((-kCbR * R - kCbG * G + kHalf * B + kOffset) >> kSumBits);
    cr[c] = static_cast<std::uint8_t>((kHalf * R - kCrG * G - kCrB * B + kOffset) >> kSumBits);
  }
}

}  // namespace

struct JpegFrameEncoder::Impl {
  struct Error {
    jpeg_error_mgr mgr;
    std::jmp_buf jump;
    char message[JMSG_LENGTH_MAX];
  };
  // libjpeg's error exit: keeps its message and returns to the setjmp of the call that failed
  // (its own default would end the process).
  static void fail(j_common_ptr c) {
    Error* e = reinterpret_cast<Error*>(c->err);
    (*c->err->format_message)(c, e->message);
    std::longjmp(e->jump, 1);
  }
  void toPlanes(const cv::Mat& bgr);

  jpeg_compress_struct cinfo_{};
  Error error_{};
  // Y at full resolution, Cb and Cr at half in both directions, each padded with copies of its
  // last column and row to whole 16 x 16 luma blocks (what libjpeg's raw input reads).
  std::vector<std::uint8_t> y_, cb_, cr_;
  int y_stride_ = 0, c_stride_ = 0, padded_rows_ = 0;
  cv::Mat bgr_planes_[3];
  std::vector<std::int32_t> sums_[3];
  std::vector<JSAMPROW> rows_[3];
  unsigned char* out_ = nullptr;
  unsigned long out_size_ = 0;
};

JpegFrameEncoder::JpegFrameEncoder() : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.cinfo_.err = jpeg_std_error(&m.error_.mgr);
  m.error_.mgr.error_exit = &Impl::fail;
  if (setjmp(m.error_.jump)) throw std::runtime_error(std::string("JPEG: ") + m.error_.message);
  jpeg_create_compress(&m.cinfo_);
}

JpegFrameEncoder::~JpegFrameEncoder() {
  jpeg_destroy_compress(&impl_->cinfo_);
  std::free(impl_->out_);
}

void JpegFrameEncoder::Impl::toPlanes(const cv::Mat& bgr) {
  const int W = bgr.cols, H = bgr.rows, CW = (W + 1) / 2, CH = (H + 1) / 2;
  y_stride_ = roundUp(W, kLumaBlockRows);
  c_stride_ = y_stride_ / 2;
  padded_rows_ = roundUp(H, kLumaBlockRows);
  y_.resize(static_cast<std::size_t>(y_stride_) * padded_rows_);
  cb_.resize(static_cast<std::size_t>(c_stride_) * (padded_rows_ / 2));
  cr_.resize(cb_.size());
  cv::split(bgr, bgr_planes_);
  for (auto& s : sums_) s.resize(static_cast<std::size_t>(2 * CW));
  for (int v = 0; v < H; v += 2) {
    const int v1 = std::min(v + 1, H - 1);  // an odd height repeats its last row
    const std::uint8_t* rows[2][3];
    for (int k = 0; k < 3; ++k) {
      rows[0][k] = bgr_planes_[k].ptr<std::uint8_t>(v);
      rows[1][k] = bgr_planes_[k].ptr<std::uint8_t>(v1);
    }
    std::int32_t* sums[3] = {sums_[0].data(), sums_[1].data(), sums_[2].data()};
    convertRowPair(rows, W, &y_[static_cast<std::size_t>(v) * y_stride_],
                   &y_[static_cast<std::size_t>(v1) * y_stride_],
                   &cb_[static_cast<std::size_t>(v / 2) * c_stride_],
                   &cr_[static_cast<std::size_t>(v / 2) * c_stride_], sums);
  }
  // The padding: copies of the last column, then of the last row (as libjpeg pads its input).
  const auto pad = [](std::vector<std::uint8_t>& plane, int stride, int cols, int rows,
                      int padded) {
    for (int v = 0; v < rows; ++v) {
      std::uint8_t* row = &plane[static_cast<std::size_t>(v) * stride];
      std::fill(row + cols, row + stride, row[cols - 1]);
    }
    for (int v = rows; v < padded; ++v)
      std::copy_n(&plane[static_cast<std::size_t>(rows - 1) * stride], stride,
                  &plane[static_cast<std::size_t>(v) * stride]);
  };
  pad(y_, y_stride_, W, H, padded_rows_);
  pad(cb_, c_stride_, CW, CH, padded_rows_ / 2);
  pad(cr_, c_stride_, CW, CH, padded_rows_ / 2);
}

std::pair<const unsigned char*, std::size_t> JpegFrameEncoder::encode(const cv::Mat& bgr) {
  Impl& m = *impl_;
  if (bgr.empty() || bgr.type() != CV_8UC3)
    throw std::invalid_argument("JpegFrameEncoder: the image must be a non-empty CV_8UC3 (got " +
                                std::to_string(bgr.cols) + " x " + std::to_string(bgr.rows) +
                                ", type " + std::to_string(bgr.type()) + ")");
  m.toPlanes(bgr);
  std::free(m.out_);
  m.out_ = nullptr;
  m.out_size_ = 0;
  if (setjmp(m.error_.jump)) {
    jpeg_abort_compress(&m.cinfo_);
    throw std::runtime_error(std::string("JPEG: ") + m.error_.message);
  }
  jpeg_mem_dest(&m.cinfo_, &m.out_, &m.out_size_);  // libjpeg allocates the buffer
  m.cinfo_.image_width = static_cast<JDIMENSION>(bgr.cols);
  m.cinfo_.image_height = static_cast<JDIMENSION>(bgr.rows);
  m.cinfo_.input_components = 3;
  m.cinfo_.in_color_space = JCS_YCbCr;
  jpeg_set_defaults(&m.cinfo_);  // YCbCr, luma 2 x 2, chroma 1 x 1: 4:2:0
  jpeg_set_quality(&m.cinfo_, kQuality, TRUE);
  m.cinfo_.raw_data_in = TRUE;
  jpeg_start_compress(&m.cinfo_, TRUE);
  std::uint8_t* planes[3] = {m.y_.data(), m.cb_.data(), m.cr_.data()};
  const int strides[3] = {m.y_stride_, m.c_stride_, m.c_stride_};
  for (int k = 0; k < 3; ++k) m.rows_[k].resize(k == 0 ? kLumaBlockRows : DCTSIZE);
  JSAMPARRAY blocks[3] = {m.rows_[0].data(), m.rows_[1].data(), m.rows_[2].data()};
  for (int v = 0; v < m.padded_rows_; v += kLumaBlockRows) {
    for (int k = 0; k < 3; ++k) {
      const int first = k == 0 ? v : v / 2;
      for (std::size_t r = 0; r < m.rows_[k].size(); ++r)
        m.rows_[k][r] = planes[k] + static_cast<std::size_t>(first + r) * strides[k];
    }
    jpeg_write_raw_data(&m.cinfo_, blocks, kLumaBlockRows);
  }
  jpeg_finish_compress(&m.cinfo_);
  return {m.out_, m.out_size_};
}

}  // namespace cinechaser
