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
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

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

// Baseline JPEG frames by libjpeg, the library OpenCV's own JPEG codec calls, with the same
// settings (its defaults at kJpegQuality), but reading the BGR rows as they are (cv::imencode
// converts every row to RGB first) and keeping one compressor for every frame.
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

  // Encodes a CV_8UC3 BGR image; the bytes stay valid until the next call. Throws
  // std::runtime_error naming libjpeg's message when it fails.
  std::pair<const unsigned char*, std::size_t> encode(const cv::Mat& bgr) {
    rows_.resize(bgr.rows);
    for (int r = 0; r < bgr.rows; ++r) rows_[r] = const_cast<JSAMPROW>(bgr.ptr<JSAMPLE>(r));
    std::free(out_);
    out_ = nullptr;
    out_size_ = 0;
    if (setjmp(error_.jump)) {
      jpeg_abort_compress(&cinfo_);
      throw std::runtime_error(std::string("JPEG: ") + error_.message);
    }
    jpeg_mem_dest(&cinfo_, &out_, &out_size_);  // libjpeg allocates the buffer
    cinfo_.image_width = static_cast<JDIMENSION>(bgr.cols);
    cinfo_.image_height = static_cast<JDIMENSION>(bgr.rows);
    cinfo_.input_components = 3;
    cinfo_.in_color_space = JCS_EXT_BGR;
    jpeg_set_defaults(&cinfo_);
    jpeg_set_quality(&cinfo_, kJpegQuality, TRUE);
    jpeg_start_compress(&cinfo_, TRUE);
    jpeg_write_scanlines(&cinfo_, rows_.data(), static_cast<JDIMENSION>(bgr.rows));
    jpeg_finish_compress(&cinfo_);
    return {out_, out_size_};
  }

 private:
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
  unsigned char* out_ = nullptr;
  unsigned long out_size_ = 0;
};

// Writes the frames (one call per frame, returning it) as an AVI of Motion-JPEG frames (each
// encoded by libjpeg), with an index, atomically. The container is written here:
// OpenCV's videoio would link FFmpeg and GStreamer into every app for the same file.
void writeAvi(const std::string& path, double fps, cv::Size size, std::size_t count,
              const std::function<cv::Mat(std::size_t)>& frame) {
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
    if (img.size() != size || img.type() != CV_8UC3)
      throw std::logic_error("writeAvi: frame size or type differs from the video's");
    std::pair<const unsigned char*, std::size_t> jpeg;
    try {
      jpeg = encoder.encode(img);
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

cv::Mat sideBySideFrame(const cv::Mat& onboard, const Figure& topdown, const RunSample& s,
                        const CameraOptions& camera) {
  const double scale = static_cast<double>(onboard.rows) / topdown.image.rows;
  int w = static_cast<int>(std::lround(topdown.image.cols * scale));
  w += w % 2;  // even frame widths suit every player
  cv::Mat out(onboard.rows, onboard.cols + w, CV_8UC3);
  onboard.copyTo(out(cv::Rect(0, 0, onboard.cols, onboard.rows)));
  cv::Mat right = out(cv::Rect(onboard.cols, 0, w, onboard.rows));
  right.setTo(cv::Scalar(255, 255, 255));
  if (topdown.image.rows == onboard.rows)  // scaled already (writeFootage scales it once)
    topdown.image.copyTo(right(cv::Rect(0, 0, topdown.image.cols, topdown.image.rows)));
  else
    cv::resize(topdown.image, right, right.size(), 0, 0, cv::INTER_AREA);
  const PlotFrame& f = topdown.frames.front();
  const auto at = [&](double x, double y) {
    const cv::Point2d p = f.toPixel(x, y) * scale;
    return cv::Point(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
  };
  const cv::Point drone = at(s.chaser.x, s.chaser.y), target = at(s.target.x, s.target.y);
  // The field of view's horizontal wedge, 4 m long.
  constexpr double kWedge = 4.0;
  for (const double side : {-1.0, 1.0}) {
    const double a = s.yaw + side * 0.5 * camera.hfov;
    cv::line(right, drone, at(s.chaser.x + kWedge * std::cos(a), s.chaser.y + kWedge * std::sin(a)),
             kFovColour, 1, cv::LINE_AA);
  }
  cv::line(right, drone, target,
           s.line_of_sight_free ? cv::Scalar(90, 90, 90) : cv::Scalar(200, 0, 200), 1, cv::LINE_AA);
  cv::circle(right, target, 4, kTargetColour, cv::FILLED, cv::LINE_AA);
  cv::circle(right, drone, 4, kDroneColour, cv::FILLED, cv::LINE_AA);
  return out;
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
  if (side) {  // drawn and scaled to the video's height once
    const Figure full = renderTopDownFigure(run, in.grid, in.figures, run.name);
    const double scale = static_cast<double>(view.height) / full.image.rows;
    cv::resize(full.image, topdown.image,
               cv::Size(static_cast<int>(std::lround(full.image.cols * scale)), view.height), 0, 0,
               cv::INTER_AREA);
    PlotFrame f = full.frames.front();
    f.area = cv::Rect(
        cv::Point(static_cast<int>(f.area.x * scale), static_cast<int>(f.area.y * scale)),
        cv::Size(static_cast<int>(f.area.width * scale), static_cast<int>(f.area.height * scale)));
    topdown.frames = {f};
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
      tiles.push_back(fr.image.clone());
      next_tile += period;
    }
    if (progress) progress(t_frame - t0, duration);
    return side ? sideBySideFrame(fr.image, topdown, s, in.camera) : fr.image;
  };
  // sideBySideFrame's size: the top-down view is scaled to the height already.
  const cv::Size size(view.width + (side ? topdown.image.cols + topdown.image.cols % 2 : 0),
                      view.height);
  const std::string video_path =
      (std::filesystem::path(dir) / (side ? kSideBySideVideoFile : kOnboardVideoFile)).string();
  writeAvi(video_path, output.video_fps, size, frames.size(), render);
  if (progress) progress(duration, duration);
  const std::string sheet_path = (std::filesystem::path(dir) / kContactSheetFile).string();
  writePng(sheet_path, contactSheet(tiles));
  return {video_path, sheet_path};
}

}  // namespace cinechaser
