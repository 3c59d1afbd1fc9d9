#include <cinechaser/report/JpegFrameEncoder.h>
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <random>
#include <stdexcept>
#include <vector>

namespace cinechaser {
namespace {

// [dB] the frames encoded here against OpenCV's own JPEG encoder (libjpeg's colour conversion and
// downsampling, at the same quality), each decoded: they differ by the rounding of the chroma's
// means (41-50 dB on the sizes below).
constexpr double kMinPsnrAgainstOpenCv = 40;
// [dB] how much closer to the original OpenCV's encoding may be than the one here.
constexpr double kMaxPsnrLoss = 0.5;
// [levels] the largest difference of a channel between the two decoded images.
constexpr double kMaxChannelDiff = 24;

// Sky-like gradients, flat shaded boxes with sharp edges, coloured lines and text, and a little
// fixed-seed noise: what the onboard view and the side-by-side frames hold.
cv::Mat testImage(int w, int h, unsigned seed) {
  cv::Mat img(h, w, CV_8UC3);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u)
      img.at<cv::Vec3b>(v, u) = cv::Vec3b(static_cast<uchar>(235 - 80 * v / h),
                                          static_cast<uchar>(218 - 60 * v / h + 20 * u / w),
                                          static_cast<uchar>(196 - 100 * v / h));
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> x(0, w - 1), y(0, h - 1), c(0, 255);
  for (int k = 0; k < 12; ++k)
    cv::rectangle(img, cv::Point(x(rng), y(rng)), cv::Point(x(rng), y(rng)),
                  cv::Scalar(c(rng), c(rng), c(rng)), cv::FILLED);
  for (int k = 0; k < 6; ++k)
    cv::line(img, cv::Point(x(rng), y(rng)), cv::Point(x(rng), y(rng)),
             cv::Scalar(c(rng), c(rng), c(rng)), 1, cv::LINE_AA);
  cv::putText(img, "t = 12.3 s", cv::Point(4, h - 6), cv::FONT_HERSHEY_SIMPLEX, 0.4,
              cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  cv::Mat noise(h, w, CV_8UC3);
  cv::randu(noise, 0, 6);
  return img + noise;
}

cv::Mat decode(const unsigned char* bytes, std::size_t n) {
  const std::vector<unsigned char> buf(bytes, bytes + n);
  return cv::imdecode(buf, cv::IMREAD_COLOR);
}

TEST(JpegFrameEncoder, AgreesWithOpenCvsEncoderAtAnySize) {
  JpegFrameEncoder encoder;
  // The video's size, the side by side's, odd sizes (padded columns and rows), one block of 4:2:0.
  // (The padding past the image's edge is copied from the last chroma column here, from the last
  // pixel column before averaging by libjpeg: on images of one chroma block, 8 x 8, the two then
  // differ by more, at 34 dB, while each is as close to the original as the other.)
  for (const cv::Size size : {cv::Size(320, 240), cv::Size(618, 240), cv::Size(97, 61),
                              cv::Size(33, 17), cv::Size(16, 16), cv::Size(9, 9)}) {
    const cv::Mat img = testImage(size.width, size.height, 7u + size.width);
    const auto [bytes, n] = encoder.encode(img);
    const cv::Mat ours = decode(bytes, n);
    ASSERT_EQ(ours.size(), size);
    ASSERT_EQ(ours.type(), CV_8UC3);
    std::vector<unsigned char> reference_bytes;
    ASSERT_TRUE(cv::imencode(".jpg", img, reference_bytes,
                             {cv::IMWRITE_JPEG_QUALITY, JpegFrameEncoder::kQuality}));
    const cv::Mat reference = cv::imdecode(reference_bytes, cv::IMREAD_COLOR);
    const double psnr_ours = cv::PSNR(img, ours), psnr_reference = cv::PSNR(img, reference);
    EXPECT_GE(cv::PSNR(ours, reference), kMinPsnrAgainstOpenCv) << size;
    EXPECT_GE(psnr_ours, psnr_reference - kMaxPsnrLoss) << size;
    EXPECT_LE(cv::norm(ours, reference, cv::NORM_INF), kMaxChannelDiff) << size;
  }
}

TEST(JpegFrameEncoder, EncodesOneFrameAfterAnotherOfOtherSizes) {
  JpegFrameEncoder encoder;
  const cv::Mat a = testImage(160, 120, 1), b = testImage(90, 50, 2);
  const cv::Mat first = decode(encoder.encode(a).first, encoder.encode(a).second);
  const auto [bytes, n] = encoder.encode(b);
  EXPECT_EQ(decode(bytes, n).size(), b.size());
  const auto [again, m] = encoder.encode(a);
  EXPECT_EQ(cv::norm(decode(again, m), first, cv::NORM_INF), 0);  // no state carried over
}

TEST(JpegFrameEncoder, RejectsEmptyAndNonBgrImages) {
  JpegFrameEncoder encoder;
  EXPECT_THROW(encoder.encode(cv::Mat()), std::invalid_argument);
  EXPECT_THROW(encoder.encode(cv::Mat(8, 8, CV_8UC1, cv::Scalar(0))), std::invalid_argument);
  EXPECT_THROW(encoder.encode(cv::Mat(8, 8, CV_32FC3, cv::Scalar(0))), std::invalid_argument);
}

}  // namespace
}  // namespace cinechaser
