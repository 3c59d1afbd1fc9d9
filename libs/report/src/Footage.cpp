#include <cinechaser/io/AtomicFile.h>
#include <cinechaser/report/Footage.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <csetjmp>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "VectorClones.h"

#include <jpeglib.h>
#ifndef JCS_EXTENSIONS
#error "the video needs libjpeg-turbo (its JCS_EXT_BGR input)"
#endif

namespace cinechaser {
namespace {

const ChoiceNames<VideoMode> kVideoModeNames = {{VideoMode::kOff, "off"},
                                                {VideoMode::kOnboard, "onboard"},
                                                {VideoMode::kSideBySide, "side_by_side"}};
const ChoiceNames<FramingGuide> kFramingGuideNames = {{FramingGuide::kOff, "off"},
                                                      {FramingGuide::kCentre, "centre"},
                                                      {FramingGuide::kThirds, "thirds"}};
const ChoiceNames<OnboardRenderer> kRendererNames = {
    {OnboardRenderer::kRaster, "raster"}, {OnboardRenderer::kSphereTrace, "sphere_trace"}};

constexpr int kContactSheetColumns = 4;
constexpr std::size_t kContactSheetMaxFrames = 40;
const cv::Scalar kDroneColour(150, 60, 0), kTargetColour(40, 40, 215), kFovColour(0, 150, 255);

// Little-endian fields of a RIFF file.
void putU32(std::string& out, std::uint32_t v) {
  for (int b = 0; b < 4; ++b) out.push_back(static_cast<char>((v >> (8 * b)) & 0xff));
}
void putU16(std::string& out, std::uint16_t v) {
  out.push_back(static_cast<char>(v & 0xff));
  out.push_back(static_cast<char>(v >> 8));
}
void putFourCc(std::string& out, const char* cc) { out.append(cc, 4); }
void setU32(std::string& out, std::size_t at, std::uint32_t v) {
  for (int b = 0; b < 4; ++b) out[at + b] = static_cast<char>((v >> (8 * b)) & 0xff);
}
// Opens a chunk or list: its id (and for a list, its type); returns where its size goes.
std::size_t openChunk(std::string& out, const char* id, const char* list_type = nullptr) {
  putFourCc(out, id);
  const std::size_t at = out.size();
  putU32(out, 0);
  if (list_type) putFourCc(out, list_type);
  return at;
}
void closeChunk(std::string& out, std::size_t size_at) {
  setU32(out, size_at, static_cast<std::uint32_t>(out.size() - size_at - 4));
  if (out.size() % 2) out.push_back('\0');  // chunks are word-aligned
}

constexpr int kJpegQuality = 90;

int roundUp(int v, int m) { return (v + m - 1) / m * m; }

// Averages of 2 x 2 pixels of a plane (w x h, both even) into out (w / 2 x h / 2, rows of
// `out_stride`), rounded as libjpeg's own 4:2:0 downsampling rounds them (a bias of 1 and 2 by
// turns); each output row's right end is repeated up to its stride. A loop the compiler
// vectorises: a pixel pair of each row read as one 16-bit word, its two bytes summed apart.
CINECHASER_VECTOR_CLONES void downsample2x2(const cv::Mat& plane, std::uint8_t* out,
                                            int out_stride) {
  const int half_w = plane.cols / 2;
  for (int r = 0; r < plane.rows / 2; ++r) {
    const std::uint8_t* a = plane.ptr<std::uint8_t>(2 * r);
    const std::uint8_t* b = plane.ptr<std::uint8_t>(2 * r + 1);
    std::uint8_t* o = out + static_cast<std::size_t>(r) * out_stride;
    for (int i = 0; i < half_w; ++i) {
      std::uint16_t pa, pb;
      std::memcpy(&pa, a + 2 * i, 2);
      std::memcpy(&pb, b + 2 * i, 2);
      const unsigned sum = (pa & 0xffu) + (pa >> 8) + (pb & 0xffu) + (pb >> 8);
      o[i] = static_cast<std::uint8_t>((sum + 1 + (i & 1)) >> 2);
    }
    std::fill(o + half_w, o + out_stride, o[half_w - 1]);
  }
}

// Baseline JPEG frames by libjpeg, the library OpenCV's own JPEG codec calls, with the same
// settings (its defaults at kJpegQuality), keeping one compressor for every frame. BGR images are
// read as they are (cv::imencode converts every row to RGB first); the Y, Cb, Cr planes of a
// frame rendered in them are handed over as raw 4:2:0 data (the chroma averaged 2 x 2 here), so
// that libjpeg converts and downsamples nothing.
class JpegEncoder {
 public:
  JpegEncoder() {
    cinfo_.err = jpeg_std_error(&error_.mgr);
    error_.mgr.error_exit = &JpegEncoder::fail;
    if (setjmp(error_.jump)) throw std::runtime_error(std::string("JPEG: ") + error_.message);
    jpeg_create_compress(&cinfo_);
  }
  ~JpegEncoder() {
    jpeg_destroy_compress(&cinfo_);
    std::free(out_);
  }
  JpegEncoder(const JpegEncoder&) = delete;
  JpegEncoder& operator=(const JpegEncoder&) = delete;

  // Encodes an image in `colours` (CV_8UC3 BGR, or the planes of an even width and height); the
  // bytes stay valid until the next call. Throws std::runtime_error naming libjpeg's message
  // when it fails.
  std::pair<const unsigned char*, std::size_t> encode(const cv::Mat& image, FrameColours colours) {
    const bool planes = colours == FrameColours::kYCbCrPlanes;
    const int height = planes ? image.rows / 3 : image.rows;
    if (planes) {
      preparePlanes(image);
    } else {
      rows_.resize(image.rows);
      for (int r = 0; r < image.rows; ++r) rows_[r] = const_cast<JSAMPROW>(image.ptr<JSAMPLE>(r));
    }
    std::free(out_);
    out_ = nullptr;
    out_size_ = 0;
    if (setjmp(error_.jump)) {
      jpeg_abort_compress(&cinfo_);
      throw std::runtime_error(std::string("JPEG: ") + error_.message);
    }
    jpeg_mem_dest(&cinfo_, &out_, &out_size_);  // libjpeg allocates the buffer
    cinfo_.image_width = static_cast<JDIMENSION>(image.cols);
    cinfo_.image_height = static_cast<JDIMENSION>(height);
    cinfo_.input_components = 3;
    cinfo_.in_color_space = planes ? JCS_YCbCr : JCS_EXT_BGR;
    jpeg_set_defaults(&cinfo_);  // 4:2:0 either way
    jpeg_set_quality(&cinfo_, kJpegQuality, TRUE);
    cinfo_.raw_data_in = planes ? TRUE : FALSE;
    jpeg_start_compress(&cinfo_, TRUE);
    if (planes) {
      const int rows = static_cast<int>(rows_.size()) / 2;
      for (int r = 0; r < rows; r += 16) {  // Y's rows, then Cb's and Cr's (half as many each)
        JSAMPARRAY data[3] = {&rows_[r], &rows_[rows + r / 2], &rows_[rows + rows / 2 + r / 2]};
        jpeg_write_raw_data(&cinfo_, data, 16);
      }
    } else {
      jpeg_write_scanlines(&cinfo_, rows_.data(), static_cast<JDIMENSION>(image.rows));
    }
    jpeg_finish_compress(&cinfo_);
    return {out_, out_size_};
  }

 private:
  // The planes as raw data, in rows_ by 16-row groups: Y padded to whole blocks (its right
  // column and bottom row repeated, as libjpeg pads an image), Cb and Cr averaged 2 x 2.
  void preparePlanes(const cv::Mat& planes) {
    const int w = planes.cols, h = planes.rows / 3;
    if (planes.type() != CV_8U || planes.rows % 3 != 0 || w % 2 != 0 || h % 2 != 0)
      throw std::logic_error(
          "JpegEncoder: the planes must be CV_8UC1 of 3 x an even height and an even width");
    const int luma_stride = roundUp(w, 8), chroma_stride = roundUp(w / 2, 8);
    const int rows = roundUp(h, 16), chroma_h = h / 2;
    luma_.resize(static_cast<std::size_t>(luma_stride) * h);
    for (int r = 0; r < h; ++r) {
      std::uint8_t* row = &luma_[static_cast<std::size_t>(r) * luma_stride];
      std::copy_n(planes.ptr<std::uint8_t>(r), w, row);
      std::fill(row + w, row + luma_stride, row[w - 1]);
    }
    rows_.resize(rows + rows);
    for (int r = 0; r < rows; ++r)
      rows_[r] = &luma_[static_cast<std::size_t>(std::min(r, h - 1)) * luma_stride];
    for (int k = 0; k < 2; ++k) {
      chroma_[k].resize(static_cast<std::size_t>(chroma_stride) * chroma_h);
      downsample2x2(planes.rowRange((k + 1) * h, (k + 2) * h), chroma_[k].data(), chroma_stride);
      for (int r = 0; r < rows / 2; ++r)
        rows_[rows + k * (rows / 2) + r] =
            &chroma_[k][static_cast<std::size_t>(std::min(r, chroma_h - 1)) * chroma_stride];
    }
  }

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
  jpeg_compress_struct cinfo_{};
  Error error_{};
  std::vector<JSAMPROW> rows_;
  std::vector<std::uint8_t> luma_, chroma_[2];
  unsigned char* out_ = nullptr;
  unsigned long out_size_ = 0;
};

// Writes the frames (one call per frame, returning it in `colours`) as an AVI of Motion-JPEG
// frames (each encoded by libjpeg), with an index, atomically. The container is written here:
// OpenCV's videoio would link FFmpeg and GStreamer into every app for the same file.
void writeAvi(const std::string& path, double fps, cv::Size size, FrameColours colours,
              std::size_t count, const std::function<cv::Mat(std::size_t)>& frame) {
  const auto w = static_cast<std::uint32_t>(size.width),
             h = static_cast<std::uint32_t>(size.height);
  const auto n = static_cast<std::uint32_t>(count);
  constexpr std::uint32_t kRateScale = 1000;  // rate / scale = fps
  const auto rate = static_cast<std::uint32_t>(std::lround(fps * kRateScale));
  std::string avi;
  const std::size_t riff = openChunk(avi, "RIFF", "AVI ");
  const std::size_t hdrl = openChunk(avi, "LIST", "hdrl");
  const std::size_t avih = openChunk(avi, "avih");
  putU32(avi, static_cast<std::uint32_t>(std::lround(1e6 / fps)));  // microseconds per frame
  putU32(avi, 0);                                                   // max bytes per second
  putU32(avi, 0);                                                   // padding granularity
  putU32(avi, 0x10);                                                // AVIF_HASINDEX
  putU32(avi, n);
  putU32(avi, 0);  // initial frames
  putU32(avi, 1);  // streams
  const std::size_t avih_buffer = avi.size();
  putU32(avi, 0);  // suggested buffer size (the largest frame, set below)
  putU32(avi, w);
  putU32(avi, h);
  for (int k = 0; k < 4; ++k) putU32(avi, 0);
  closeChunk(avi, avih);
  const std::size_t strl = openChunk(avi, "LIST", "strl");
  const std::size_t strh = openChunk(avi, "strh");
  putFourCc(avi, "vids");
  putFourCc(avi, "MJPG");
  putU32(avi, 0);  // flags
  putU16(avi, 0);  // priority
  putU16(avi, 0);  // language
  putU32(avi, 0);  // initial frames
  putU32(avi, kRateScale);
  putU32(avi, rate);
  putU32(avi, 0);  // start
  putU32(avi, n);  // length in frames
  const std::size_t strh_buffer = avi.size();
  putU32(avi, 0);           // suggested buffer size
  putU32(avi, 0xffffffff);  // quality: default
  putU32(avi, 0);           // sample size: varies
  putU16(avi, 0);
  putU16(avi, 0);
  putU16(avi, static_cast<std::uint16_t>(w));
  putU16(avi, static_cast<std::uint16_t>(h));
  closeChunk(avi, strh);
  const std::size_t strf = openChunk(avi, "strf");  // BITMAPINFOHEADER
  putU32(avi, 40);
  putU32(avi, w);
  putU32(avi, h);
  putU16(avi, 1);   // planes
  putU16(avi, 24);  // bits per pixel
  putFourCc(avi, "MJPG");
  putU32(avi, w * h * 3);
  for (int k = 0; k < 4; ++k) putU32(avi, 0);
  closeChunk(avi, strf);
  closeChunk(avi, strl);
  closeChunk(avi, hdrl);

  const std::size_t movi = openChunk(avi, "LIST", "movi");
  const std::size_t movi_type = movi + 4;  // index offsets count from the list's type
  std::vector<std::pair<std::uint32_t, std::uint32_t>> index;  // offset, size
  std::uint32_t largest = 0;
  JpegEncoder encoder;
  for (std::size_t k = 0; k < count; ++k) {
    const cv::Mat img = frame(k);
    const bool planes = colours == FrameColours::kYCbCrPlanes;
    if (img.size() != (planes ? cv::Size(size.width, 3 * size.height) : size) ||
        img.type() != (planes ? CV_8U : CV_8UC3))
      throw std::logic_error("writeAvi: frame size or type differs from the video's");
    std::pair<const unsigned char*, std::size_t> jpeg;
    try {
      jpeg = encoder.encode(img, colours);
    } catch (const std::runtime_error& e) {
      throw std::runtime_error("cannot encode frame " + std::to_string(k) + " of '" + path +
                               "': " + e.what());
    }
    const auto bytes = static_cast<std::uint32_t>(jpeg.second);
    index.emplace_back(static_cast<std::uint32_t>(avi.size() - movi_type), bytes);
    largest = std::max(largest, bytes);
    const std::size_t chunk = openChunk(avi, "00dc");
    avi.append(reinterpret_cast<const char*>(jpeg.first), jpeg.second);
    closeChunk(avi, chunk);
  }
  closeChunk(avi, movi);
  const std::size_t idx1 = openChunk(avi, "idx1");
  for (const auto& [offset, bytes] : index) {
    putFourCc(avi, "00dc");
    putU32(avi, 0x10);  // AVIIF_KEYFRAME
    putU32(avi, offset);
    putU32(avi, bytes);
  }
  closeChunk(avi, idx1);
  closeChunk(avi, riff);
  setU32(avi, avih_buffer, largest);
  setU32(avi, strh_buffer, largest);
  if (avi.size() > 0xffffffffULL)
    throw std::runtime_error("the video '" + path + "' would exceed the AVI limit of 4 GB");
  writeFileAtomic(path, avi);
}

cv::Mat contactSheet(const std::vector<cv::Mat>& tiles) {
  const int cols = std::min<int>(kContactSheetColumns, static_cast<int>(tiles.size()));
  const int rows = (static_cast<int>(tiles.size()) + cols - 1) / cols;
  const cv::Size t = tiles.front().size();
  constexpr int kGap = 4;
  cv::Mat sheet(rows * t.height + (rows + 1) * kGap, cols * t.width + (cols + 1) * kGap, CV_8UC3,
                cv::Scalar(40, 40, 40));
  for (std::size_t i = 0; i < tiles.size(); ++i) {
    const int r = static_cast<int>(i) / cols, c = static_cast<int>(i) % cols;
    tiles[i].copyTo(sheet(
        cv::Rect(kGap + c * (t.width + kGap), kGap + r * (t.height + kGap), t.width, t.height)));
  }
  return sheet;
}

}  // namespace

const char* toString(VideoMode mode) { return choiceName(mode, kVideoModeNames); }

void OutputOptions::loadFromConfigFile(const mrpt::config::CConfigFileBase& c,
                                       const std::string& s) {
  loadChoice(c, s, "video", video, kVideoModeNames);
  MRPT_LOAD_CONFIG_VAR(video_width, int, c, s);
  MRPT_LOAD_CONFIG_VAR(video_height, int, c, s);
  MRPT_LOAD_CONFIG_VAR(video_fps, double, c, s);
  MRPT_LOAD_CONFIG_VAR(contact_sheet_period_s, double, c, s);
  loadChoice(c, s, "framing_guide", framing_guide, kFramingGuideNames);
  MRPT_LOAD_CONFIG_VAR(scene3d, bool, c, s);
  loadChoice(c, s, "renderer", renderer, kRendererNames);
  MRPT_LOAD_CONFIG_VAR(render_threads, int, c, s);
}

void OutputOptions::saveToConfigFile(mrpt::config::CConfigFileBase& c, const std::string& s) const {
  saveChoice(c, s, "video", video, kVideoModeNames,
             "video of the onboard view: " + choiceList(kVideoModeNames));
  MRPT_SAVE_CONFIG_VAR_COMMENT(video_width, "[px] width of the onboard view");
  MRPT_SAVE_CONFIG_VAR_COMMENT(video_height, "[px] height of the onboard view and the video");
  MRPT_SAVE_CONFIG_VAR_COMMENT(video_fps, "[Hz] video frames per second of run time");
  MRPT_SAVE_CONFIG_VAR_COMMENT(contact_sheet_period_s,
                               "[s] run time between the contact sheet's frames");
  saveChoice(c, s, "framing_guide", framing_guide, kFramingGuideNames,
             "guide drawn over the onboard view: " + choiceList(kFramingGuideNames));
  MRPT_SAVE_CONFIG_VAR_COMMENT(scene3d, "write the run as an MRPT 3D scene (run.3Dscene)");
  saveChoice(c, s, "renderer", renderer, kRendererNames,
             "how the onboard view is rendered: " + choiceList(kRendererNames));
  MRPT_SAVE_CONFIG_VAR_COMMENT(render_threads, "[-] threads per onboard frame (0: one per core)");
}

void OutputOptions::validate(const std::string& s) const {
  requireOption(video_width >= 16 && video_width <= 4096 && video_width % 2 == 0, s, "video_width",
                video_width, "must be even and in [16, 4096]");
  requireOption(video_height >= 16 && video_height <= 4096 && video_height % 2 == 0, s,
                "video_height", video_height, "must be even and in [16, 4096]");
  requireOption(std::isfinite(video_fps) && video_fps >= 1 && video_fps <= 120, s, "video_fps",
                video_fps, "must be in [1, 120]");
  requireOption(std::isfinite(contact_sheet_period_s) && contact_sheet_period_s > 0, s,
                "contact_sheet_period_s", contact_sheet_period_s, "must be > 0");
  requireOption(render_threads >= 0 && render_threads <= 256, s, "render_threads", render_threads,
                "must be in [0, 256]");
}

std::vector<std::size_t> videoFrameSamples(const RunRecord& run, double fps) {
  if (!(fps > 0)) throw std::invalid_argument("videoFrameSamples: fps must be > 0");
  const auto& S = run.samples;
  if (S.empty()) return {};
  const double t0 = S.front().t, duration = S.back().t - t0;
  const auto count =
      std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(duration * fps)));
  std::vector<std::size_t> out(count);
  std::size_t i = 0;
  for (std::size_t k = 0; k < count; ++k) {
    const double t = t0 + static_cast<double>(k) / fps + 1e-9;
    while (i + 1 < S.size() && S[i + 1].t <= t) ++i;
    out[k] = i;
  }
  return out;
}

namespace {

// The planes of an image in `colours`: the image itself (BGR), or its Y, Cb and Cr rows.
std::vector<cv::Mat> planesOf(const cv::Mat& image, FrameColours colours) {
  if (colours == FrameColours::kBgr) return {image};
  const int h = image.rows / 3;
  return {image.rowRange(0, h), image.rowRange(h, 2 * h), image.rowRange(2 * h, 3 * h)};
}

// The width of the top-down view beside an onboard view of height h: the figure's at that
// height, made even (even frame widths suit every player).
int sideWidth(const cv::Mat& figure, int h) {
  const int w = static_cast<int>(std::lround(figure.cols * static_cast<double>(h) / figure.rows));
  return w + w % 2;
}

// sideBySideFrame in `colours`: `onboard` and `right_image` (the image of the top-down figure
// `topdown`, scaled to the onboard view's height) in them.
cv::Mat sideBySide(const cv::Mat& onboard, const cv::Mat& right_image, FrameColours colours,
                   const Figure& topdown, const RunSample& s, const CameraOptions& camera) {
  const int h = colours == FrameColours::kBgr ? onboard.rows : onboard.rows / 3;
  const double scale = static_cast<double>(h) / topdown.image.rows;
  const int w = right_image.cols + right_image.cols % 2;  // even, as sideWidth
  cv::Mat out(onboard.rows, onboard.cols + w, onboard.type());
  cv::Mat right = out(cv::Rect(onboard.cols, 0, w, onboard.rows));
  drawInColours(right, colours, cv::Scalar(255, 255, 255),
                [](cv::Mat& m, const cv::Scalar& c) { m.setTo(c); });
  const std::vector<cv::Mat> from = planesOf(onboard, colours), to = planesOf(out, colours),
                             figure = planesOf(right_image, colours);
  for (std::size_t k = 0; k < to.size(); ++k) {
    from[k].copyTo(to[k](cv::Rect(0, 0, onboard.cols, h)));
    figure[k].copyTo(to[k](cv::Rect(onboard.cols, 0, figure[k].cols, h)));
  }
  const PlotFrame& f = topdown.frames.front();
  const auto at = [&](double x, double y) {
    const cv::Point2d p = f.toPixel(x, y) * scale;
    return cv::Point(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
  };
  const cv::Point drone = at(s.chaser.x, s.chaser.y), target = at(s.target.x, s.target.y);
  const auto line = [&](cv::Point a, cv::Point b, const cv::Scalar& colour) {
    drawInColours(right, colours, colour,
                  [&](cv::Mat& m, const cv::Scalar& c) { cv::line(m, a, b, c, 1, cv::LINE_AA); });
  };
  const auto disc = [&](cv::Point p, const cv::Scalar& colour) {
    drawInColours(right, colours, colour, [&](cv::Mat& m, const cv::Scalar& c) {
      cv::circle(m, p, 4, c, cv::FILLED, cv::LINE_AA);
    });
  };
  // The field of view's horizontal wedge, 4 m long.
  constexpr double kWedge = 4.0;
  for (const double side : {-1.0, 1.0}) {
    const double a = s.yaw + side * 0.5 * camera.hfov;
    line(drone, at(s.chaser.x + kWedge * std::cos(a), s.chaser.y + kWedge * std::sin(a)),
         kFovColour);
  }
  line(drone, target, s.line_of_sight_free ? cv::Scalar(90, 90, 90) : cv::Scalar(200, 0, 200));
  disc(target, kTargetColour);
  disc(drone, kDroneColour);
  return out;
}

}  // namespace

cv::Mat sideBySideFrame(const cv::Mat& onboard, const Figure& topdown, const RunSample& s,
                        const CameraOptions& camera) {
  if (topdown.image.rows == onboard.rows)  // at the onboard view's height already
    return sideBySide(onboard, topdown.image, FrameColours::kBgr, topdown, s, camera);
  cv::Mat right;
  cv::resize(topdown.image, right, cv::Size(sideWidth(topdown.image, onboard.rows), onboard.rows),
             0, 0, cv::INTER_AREA);
  return sideBySide(onboard, right, FrameColours::kBgr, topdown, s, camera);
}

std::vector<std::string> writeFootage(const std::string& dir, const FootageInput& in,
                                      const OutputOptions& output,
                                      const ProgressCallback& progress) {
  output.validate("output");
  if (output.video == VideoMode::kOff) return {};
  if (in.run == nullptr || in.run->samples.empty())
    throw std::invalid_argument("writeFootage: a run without samples has no footage");
  const RunRecord& run = *in.run;
  const auto& S = run.samples;
  const std::vector<std::size_t> frames = videoFrameSamples(run, output.video_fps);
  OnboardViewOptions view;
  view.width = output.video_width;
  view.height = output.video_height;
  view.guide = output.framing_guide;
  view.renderer = output.renderer;
  view.threads = output.render_threads;
  // Rendered in the planes the JPEG encoder takes: libjpeg converts and downsamples nothing.
  view.colours = FrameColours::kYCbCrPlanes;
  view.depth_and_kind = false;  // the video shows the image alone
  OnboardWorld world = in.world;
  VoxelMesh mesh;  // built once, for the raster renderer
  if (view.renderer == OnboardRenderer::kRaster && world.mesh == nullptr) {
    if (in.voxels == nullptr)
      throw std::invalid_argument("writeFootage: the raster renderer needs a voxel grid or mesh");
    mesh = meshOccupiedVoxels(*in.voxels);
    world.mesh = &mesh;
  }
  const double t0 = S.front().t, duration = S.back().t - t0;

  const bool side = output.video == VideoMode::kSideBySide;
  Figure topdown;
  cv::Mat topdown_planes;
  if (side) {  // drawn, scaled to the video's height and converted once
    topdown = renderTopDownFigure(run, in.grid, in.figures, run.name);
    cv::Mat scaled;
    cv::resize(topdown.image, scaled, cv::Size(sideWidth(topdown.image, view.height), view.height),
               0, 0, cv::INTER_AREA);
    topdown_planes = bgrToPlanes(scaled);
  }
  // Contact-sheet frames: the first frame at or after each multiple of the period.
  const double period = std::max(output.contact_sheet_period_s,
                                 duration / static_cast<double>(kContactSheetMaxFrames - 1));
  std::vector<cv::Mat> tiles;
  double next_tile = t0;

  const auto render = [&](std::size_t k) {
    const RunSample& s = S[frames[k]];
    const OnboardFrame fr = renderOnboardView(world, s, cameraPoseAt(s), in.camera, view);
    const double t_frame = t0 + static_cast<double>(k) / output.video_fps;
    if (t_frame + 1e-9 >= next_tile) {
      tiles.push_back(planesToBgr(fr.image));
      next_tile += period;
    }
    if (progress) progress(t_frame - t0, duration);
    return side ? sideBySide(fr.image, topdown_planes, view.colours, topdown, s, in.camera)
                : fr.image;
  };
  const cv::Size size(view.width + (side ? topdown_planes.cols : 0), view.height);
  const std::string video_path =
      (std::filesystem::path(dir) / (side ? kSideBySideVideoFile : kOnboardVideoFile)).string();
  writeAvi(video_path, output.video_fps, size, view.colours, frames.size(), render);
  if (progress) progress(duration, duration);
  const std::string sheet_path = (std::filesystem::path(dir) / kContactSheetFile).string();
  writePng(sheet_path, contactSheet(tiles));
  return {video_path, sheet_path};
}

}  // namespace cinechaser
