#include <cinechaser/report/Figures.h>
#include <cinechaser/report/OnboardView.h>

#include "OnboardShading.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace cinechaser {
namespace onboard {

double rayCapsule(const TPoint3D& o, const TPoint3D& d, const TPoint3D& a, const TPoint3D& b,
                  double r) {
  const TPoint3D ab = b - a, ao = o - a;
  const double L2 = dot(ab, ab);
  double best = kInf;
  const auto sphere = [&](const TPoint3D& c) {
    const TPoint3D oc = o - c;
    const double B = dot(d, oc), C = dot(oc, oc) - r * r, disc = B * B - C;
    if (disc < 0) return;
    const double s = std::sqrt(disc);
    const double t = -B - s >= 0 ? -B - s : -B + s;
    if (t >= 0) best = std::min(best, t);
  };
  sphere(a);
  if (L2 > 1e-12) {
    sphere(b);
    // The side: |(ao + t d) x ab|^2 = r^2 |ab|^2 with the foot of the point inside the segment.
    const double dab = dot(d, ab), aoab = dot(ao, ab);
    const double A = L2 - dab * dab, B = L2 * dot(d, ao) - aoab * dab,
                 C = L2 * dot(ao, ao) - aoab * aoab - r * r * L2;
    const double disc = B * B - A * C;
    if (A > 1e-12 && disc >= 0) {
      for (const double t : {(-B - std::sqrt(disc)) / A, (-B + std::sqrt(disc)) / A}) {
        const double foot = aoab + t * dab;
        if (t >= 0 && foot >= 0 && foot <= L2) {
          best = std::min(best, t);
          break;
        }
      }
    }
  }
  return best;
}

TPoint3D capsuleNormal(const TPoint3D& p, const TPoint3D& a, const TPoint3D& b) {
  const TPoint3D ab = b - a;
  const double L2 = dot(ab, ab);
  const double s = L2 > 1e-12 ? std::clamp(dot(p - a, ab) / L2, 0.0, 1.0) : 0.0;
  TPoint3D n = p - (a + ab * s);
  const double len = n.norm();
  return len > 0 ? n * (1.0 / len) : TPoint3D(0, 0, 1);
}

const TPoint3D& sunDirection() {
  static const TPoint3D sun = [] {
    const TPoint3D v(0.45, 0.3, 0.84);
    return v * (1.0 / v.norm());
  }();
  return sun;
}

void forRowBands(int height, int threads, const std::function<void(int, int)>& rows) {
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  const int n = std::min(height, threads > 0 ? threads : static_cast<int>(hw));
  std::vector<std::thread> pool;
  for (int b = 1; b < n; ++b) pool.emplace_back(rows, b * height / n, (b + 1) * height / n);
  rows(0, height / n);
  for (auto& th : pool) th.join();
}

}  // namespace onboard

namespace {

using namespace onboard;

constexpr int kMaxSteps = 400;         // sphere-tracing steps per ray
constexpr int kBisections = 8;         // refinement of a crossing: 2^-8 of the last step
constexpr double kMinStepCells = 0.4;  // [cells] smallest step: obstacles are at least a cell thick
// [cells] how far phi may exceed the distance to the nearest surface: phi is measured between
// cell centres, a surface is a cell face (half a cell diagonal away from its centre).
constexpr double kFieldOvershootCells = 0.87;

// Entry and exit of the ray o + t d in the box [lo, hi]; false when it misses.
bool rayBox(const TPoint3D& o, const TPoint3D& d, const TPoint3D& lo, const TPoint3D& hi,
            double* t0, double* t1) {
  double a = 0, b = kInf;
  const double os[3] = {o.x, o.y, o.z}, ds[3] = {d.x, d.y, d.z}, los[3] = {lo.x, lo.y, lo.z},
               his[3] = {hi.x, hi.y, hi.z};
  for (int k = 0; k < 3; ++k) {
    if (std::abs(ds[k]) < 1e-12) {
      if (os[k] < los[k] || os[k] > his[k]) return false;
      continue;
    }
    double ta = (los[k] - os[k]) / ds[k], tb = (his[k] - os[k]) / ds[k];
    if (ta > tb) std::swap(ta, tb);
    a = std::max(a, ta);
    b = std::min(b, tb);
  }
  *t0 = a;
  *t1 = b;
  return a <= b;
}

// The value of the cell holding a point (clamped to the grid), inline: the tracer's hot path.
class CellLookup {
 public:
  explicit CellLookup(const Esdf& field)
      : data_(field.data().data()), g_(field.geometry()), inv_res_(1.0 / g_.resolution) {}
  double at(const TPoint3D& p) const {
    const auto index = [&](double v, double lo, int n) {
      return std::clamp(static_cast<int>((v - lo) * inv_res_), 0, n - 1);
    };
    const std::size_t i = index(p.x, g_.min.x, g_.nx), j = index(p.y, g_.min.y, g_.ny),
                      k = index(p.z, g_.min.z, g_.nz);
    return data_[i + g_.nx * (j + g_.ny * k)];
  }

 private:
  const float* data_;
  GridGeometry g_;
  double inv_res_;
};

// First t in [t0, t1] at which the trilinear field reaches phi <= 0 along o + t d (inf: none).
// Far from surfaces the step is the value of the cell holding the point, less what it may exceed
// the distance to a cell face by (its centre is up to half a diagonal away, and so is the face
// from the nearest occupied centre); near them, the trilinear value less the latter.
double traceField(const Esdf& field, const CellLookup& cells, const TPoint3D& o, const TPoint3D& d,
                  double t0, double t1) {
  const double res = field.geometry().resolution;
  const double min_step = kMinStepCells * res, overshoot = kFieldOvershootCells * res,
               near = 2 * res;
  double t = t0, t_prev = t0;
  for (int i = 0; i < kMaxSteps && t <= t1; ++i) {
    const TPoint3D p = o + d * t;
    const double cell = cells.at(p);
    double step = cell - 2 * overshoot;
    if (cell <= near) {
      const double phi = field.distance(p);
      if (phi <= 0) {
        if (i == 0) return t;  // starts inside an obstacle
        double lo = t_prev, hi = t;
        for (int k = 0; k < kBisections; ++k) {
          const double mid = 0.5 * (lo + hi);
          (field.distance(o + d * mid) <= 0 ? hi : lo) = mid;
        }
        return hi;
      }
      step = phi - overshoot;
    }
    t_prev = t;
    t += std::max(step, min_step);
  }
  return kInf;
}

// Anti-aliased text in OpenCV's Hershey simplex font, drawn from coverage masks of its glyphs
// rendered once per size (cv::putText at each frame costs more than the rest of the overlays).
// Each mask is the glyph drawn by cv::putText alone, in white on black, at an integer pen
// position; the text is stamped glyph by glyph with the pen advanced by each glyph's width.
class GlyphStamps {
 public:
  GlyphStamps(double scale, int thickness) : scale_(scale), thickness_(thickness) {
    int baseline = 0;
    const cv::Size box =
        cv::getTextSize("Hg", cv::FONT_HERSHEY_SIMPLEX, scale, thickness, &baseline);
    pad_ = 2 + thickness;
    ascent_ = box.height;
    height_ = box.height + baseline + 2 * pad_;
  }
  // Blends `colour` (BGR) into `img` (in `colours`) by the coverage of `text` with its pen
  // starting at `org` (the left end of its baseline, as for cv::putText). The planes of a
  // planar image are blended in the same pass, each with its level of the colour.
  void draw(cv::Mat& img, FrameColours colours, const std::string& text, cv::Point org,
            const cv::Scalar& colour) {
    double pen = org.x;
    const bool planes = colours == FrameColours::kYCbCrPlanes;
    const int h = planes ? img.rows / 3 : img.rows, step = planes ? 1 : 3;
    const cv::Vec3d levels = planes ? toYCbCr({colour[0], colour[1], colour[2]})
                                    : cv::Vec3d(colour[0], colour[1], colour[2]);
    const float c[3] = {static_cast<float>(levels[0]), static_cast<float>(levels[1]),
                        static_cast<float>(levels[2])};
    for (const char ch : text) {
      const Glyph& g = glyph(ch);
      const cv::Point at =
          cv::Point(static_cast<int>(std::lround(pen)) - pad_, org.y - ascent_ - pad_) + g.offset;
      const cv::Rect dst = cv::Rect(at, g.coverage.size()) & cv::Rect(0, 0, img.cols, h);
      for (int y = dst.y; y < dst.br().y; ++y) {
        const std::uint8_t* a = g.coverage.ptr<std::uint8_t>(y - at.y) + (dst.x - at.x);
        std::uint8_t* p[3];
        for (int k = 0; k < 3; ++k)
          p[k] = planes ? img.ptr<std::uint8_t>(k * h + y) + dst.x
                        : img.ptr<std::uint8_t>(y) + 3 * dst.x + k;
        for (int x = 0; x < dst.width; ++x) {
          if (a[x] == 0) continue;
          const float s = a[x] * (1.0f / 255);
          for (int k = 0; k < 3; ++k) {
            std::uint8_t& v = p[k][x * step];
            v = static_cast<std::uint8_t>(v + (c[k] - v) * s + 0.5f);
          }
        }
      }
      pen += g.advance;
    }
  }

 private:
  struct Glyph {
    cv::Mat coverage;  // CV_8U, the box of its non-zero pixels
    cv::Point offset;  // of that box in the glyph's whole mask
    double advance = 0;
    bool ready = false;
  };
  const Glyph& glyph(char ch) {
    Glyph& g = glyphs_[static_cast<unsigned char>(ch)];
    if (!g.ready) {
      const std::string one(1, ch);
      // The pen's advance: putText moves it by the glyph's width in font units times the scale.
      g.advance = cv::getTextSize(one, cv::FONT_HERSHEY_SIMPLEX, 1.0, 0, nullptr).width * scale_;
      g.coverage =
          cv::Mat::zeros(height_, static_cast<int>(std::ceil(g.advance)) + 2 * pad_, CV_8U);
      cv::putText(g.coverage, one, {pad_, pad_ + ascent_}, cv::FONT_HERSHEY_SIMPLEX, scale_,
                  cv::Scalar(255), thickness_, cv::LINE_AA);
      // Only the box of its non-zero pixels is stamped (a space's is empty).
      const cv::Rect ink = cv::boundingRect(g.coverage);
      g.offset = ink.tl();
      g.coverage = g.coverage(ink).clone();
      g.ready = true;
    }
    return g;
  }
  double scale_;
  int thickness_, pad_ = 0, ascent_ = 0, height_ = 0;
  std::array<Glyph, 256> glyphs_;
};

// Text in `colour` (BGR) outlined in black, as cv::putText would draw it twice (thickness 3,
// then 1), on an image in `colours`.
void outlinedText(cv::Mat& img, FrameColours colours, const std::string& s, cv::Point org,
                  double scale, const cv::Scalar& colour) {
  struct Stamps {
    double scale;
    GlyphStamps outline, fill;
  };
  thread_local std::vector<std::unique_ptr<Stamps>> cache;  // per text size
  auto it =
      std::find_if(cache.begin(), cache.end(), [&](const auto& c) { return c->scale == scale; });
  if (it == cache.end()) {
    cache.push_back(std::make_unique<Stamps>(Stamps{scale, {scale, 3}, {scale, 1}}));
    it = cache.end() - 1;
  }
  (*it)->outline.draw(img, colours, s, org, cv::Scalar(0, 0, 0));
  (*it)->fill.draw(img, colours, s, org, colour);
}

// A line one pixel wide from a to b inclusive, clipped to the image, as cv::line draws it with
// LINE_8; along a row or a column it is written here (cv::line costs more on a plane than the
// rest of the overlays).
void line8(cv::Mat& m, cv::Point a, cv::Point b, const cv::Scalar& colour) {
  if (a.x != b.x && a.y != b.y) {
    cv::line(m, a, b, colour, 1, cv::LINE_8);
    return;
  }
  const int n = m.channels();
  const std::uint8_t level[3] = {cv::saturate_cast<std::uint8_t>(colour[0]),
                                 cv::saturate_cast<std::uint8_t>(colour[1]),
                                 cv::saturate_cast<std::uint8_t>(colour[2])};
  const int x0 = std::max(0, std::min(a.x, b.x)), x1 = std::min(m.cols - 1, std::max(a.x, b.x)),
            y0 = std::max(0, std::min(a.y, b.y)), y1 = std::min(m.rows - 1, std::max(a.y, b.y));
  if (x0 > x1 || y0 > y1) return;
  if (n == 1 && y0 == y1) {  // along a row of a plane: a run of bytes
    std::fill(m.ptr<std::uint8_t>(y0) + x0, m.ptr<std::uint8_t>(y0) + x1 + 1, level[0]);
    return;
  }
  if (n == 1) {  // down a column of a plane: one byte a row
    const std::size_t step = m.step[0];
    std::uint8_t* p = m.ptr<std::uint8_t>(y0) + x0;
    for (int y = y0; y <= y1; ++y, p += step) *p = level[0];
    return;
  }
  for (int y = y0; y <= y1; ++y) {
    std::uint8_t* row = m.ptr<std::uint8_t>(y);
    for (int x = x0; x <= x1; ++x)
      for (int k = 0; k < n; ++k) row[x * n + k] = level[k];
  }
}

void drawOverlays(OnboardFrame& fr, const RunSample& s, const CameraPose& pose,
                  const CameraOptions& cam, const OnboardViewOptions& opt) {
  cv::Mat& img = fr.image;
  const FrameColours colours = opt.colours;
  const int W = opt.width, H = opt.height;
  const double scale = std::max(0.35, H / 600.0);
  const auto line = [&](cv::Point a, cv::Point b, const cv::Scalar& bgr) {
    drawInColours(img, colours, bgr, [&](cv::Mat& m, const cv::Scalar& c) { line8(m, a, b, c); });
  };
  const cv::Scalar guide(235, 235, 235);
  if (opt.guide == FramingGuide::kThirds) {
    for (int k = 1; k <= 2; ++k) {
      line({k * W / 3, 0}, {k * W / 3, H - 1}, guide);
      line({0, k * H / 3}, {W - 1, k * H / 3}, guide);
    }
  } else if (opt.guide == FramingGuide::kCentre) {
    const int c = std::max(4, H / 20);
    line({W / 2 - c, H / 2}, {W / 2 + c, H / 2}, guide);
    line({W / 2, H / 2 - c}, {W / 2, H / 2 + c}, guide);
  }
  // The target's box: the image of its capsule's bounding box.
  const double r = opt.target_radius;
  double u0 = kInf, v0 = kInf, u1 = -kInf, v1 = -kInf;
  bool all_in_front = true;
  for (int k = 0; k < 8; ++k) {
    const TPoint3D c(
        std::min(s.target.x, s.aim.x) + ((k & 1) ? -r : r),
        std::min(s.target.y, s.aim.y) + ((k & 2) ? -r : r),
        (k & 4) ? std::max(s.target.z, s.aim.z) + r : std::min(s.target.z, s.aim.z) - r);
    const auto p = projectToPixel(pose, cam, W, H, c);
    if (!p) {
      all_in_front = false;
      break;
    }
    u0 = std::min(u0, p->x), v0 = std::min(v0, p->y), u1 = std::max(u1, p->x),
    v1 = std::max(v1, p->y);
  }
  if (all_in_front && u1 >= 0 && v1 >= 0 && u0 < W && v0 < H) {
    const cv::Scalar colour =
        s.line_of_sight_free ? cv::Scalar(60, 220, 60) : cv::Scalar(200, 0, 200);
    const cv::Point a(static_cast<int>(u0), static_cast<int>(v0)),
        b(static_cast<int>(u1), static_cast<int>(v1));
    // Its outline, as cv::rectangle draws one of width 1.
    line(a, {b.x, a.y}, colour);
    line({b.x, a.y}, b, colour);
    line(b, {a.x, b.y}, colour);
    line({a.x, b.y}, a, colour);
  }
  if (!s.line_of_sight_free) {
    drawInColours(img, colours, cv::Scalar(200, 0, 200), [&](cv::Mat& m, const cv::Scalar& c) {
      cv::rectangle(m, {0, 0}, {W - 1, H - 1}, c, std::max(2, H / 80));
    });
    outlinedText(img, colours, "LINE OF SIGHT BLOCKED", {6, H - 8}, scale,
                 cv::Scalar(230, 80, 230));
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "t = %.1f s", s.t);
  outlinedText(img, colours, buf, {6, static_cast<int>(6 + 28 * scale)}, scale,
               cv::Scalar(255, 255, 255));
}

}  // namespace

cv::Vec3d toYCbCr(const cv::Vec3d& bgr) {
  const double b = bgr[0], g = bgr[1], r = bgr[2];
  return {0.299 * r + 0.587 * g + 0.114 * b, 128 - 0.168736 * r - 0.331264 * g + 0.5 * b,
          128 + 0.5 * r - 0.418688 * g - 0.081312 * b};
}

cv::Mat bgrToPlanes(const cv::Mat& bgr) {
  if (bgr.type() != CV_8UC3) throw std::invalid_argument("bgrToPlanes: the image must be CV_8UC3");
  cv::Mat ycrcb;
  cv::cvtColor(bgr, ycrcb, cv::COLOR_BGR2YCrCb);
  cv::Mat planes(3 * bgr.rows, bgr.cols, CV_8U);
  const int h = bgr.rows;
  cv::Mat out[3] = {planes.rowRange(0, h), planes.rowRange(h, 2 * h),
                    planes.rowRange(2 * h, 3 * h)};
  const int from_to[] = {0, 0, 2, 1, 1, 2};  // Y, Cr, Cb -> Y, Cb, Cr
  cv::mixChannels(&ycrcb, 1, out, 3, from_to, 3);
  return planes;
}

cv::Mat planesToBgr(const cv::Mat& planes) {
  if (planes.type() != CV_8U || planes.rows % 3 != 0)
    throw std::invalid_argument("planesToBgr: the planes must be CV_8UC1 of 3 x height rows");
  const int h = planes.rows / 3;
  const cv::Mat in[3] = {planes.rowRange(0, h), planes.rowRange(2 * h, 3 * h),
                         planes.rowRange(h, 2 * h)};  // as Y, Cr, Cb
  cv::Mat ycrcb, bgr;
  cv::merge(in, 3, ycrcb);
  cv::cvtColor(ycrcb, bgr, cv::COLOR_YCrCb2BGR);
  return bgr;
}

void drawInColours(cv::Mat& image, FrameColours colours, const cv::Scalar& bgr,
                   const std::function<void(cv::Mat&, const cv::Scalar&)>& draw) {
  if (colours == FrameColours::kBgr) {
    draw(image, bgr);
    return;
  }
  const int h = image.rows / 3;
  const cv::Vec3d levels = toYCbCr({bgr[0], bgr[1], bgr[2]});
  for (int k = 0; k < 3; ++k) {
    cv::Mat plane = image.rowRange(k * h, (k + 1) * h);
    draw(plane, cv::Scalar(levels[k]));
  }
}

CameraPose cameraPoseAt(const RunSample& sample) {
  return {sample.chaser, sample.yaw, sample.pitch};
}

double groundHeight(const OccupancyGrid& grid, double floor_fraction) {
  const GridGeometry& g = grid.geometry();
  const std::vector<bool> floor = floorLayers(grid, floor_fraction);
  int k = 0;
  while (k < g.nz && floor[k]) ++k;
  return g.min.z + k * g.resolution;
}

TPoint3D pixelRay(const CameraPose& pose, const CameraOptions& camera, int width, int height,
                  double u, double v) {
  return rayThrough(cameraAxes(pose, camera), width, height, u, v);
}

std::optional<cv::Point2d> projectToPixel(const CameraPose& pose, const CameraOptions& camera,
                                          int width, int height, const TPoint3D& point) {
  const CameraAxes a = cameraAxes(pose, camera);
  const TPoint3D d = point - pose.position;
  const double df = dot(d, a.f);
  if (!(df > 1e-9)) return std::nullopt;
  const double x = dot(d, a.r) / (df * a.tan_h), y = dot(d, a.u) / (df * a.tan_v);
  return cv::Point2d(0.5 * (x + 1) * width - 0.5, 0.5 * (1 - y) * height - 0.5);
}

namespace {

// The sphere tracer: fills `fr`'s image, depth and kind (no overlays) from world.field.
void sphereTraceOnboardView(const OnboardWorld& world, const RunSample& sample,
                            const CameraPose& pose, const CameraOptions& camera,
                            const OnboardViewOptions& opt, OnboardFrame& fr) {
  const Esdf& field = *world.field;
  const GridGeometry& g = field.geometry();
  const TPoint3D lo = g.min, hi = g.max();
  const CameraAxes axes = cameraAxes(pose, camera);
  const TPoint3D& o = pose.position;
  const double top = std::max(hi.z, world.ground_z);
  const CellLookup cells(field);
  // The ground's checkerboard of 1 m squares.
  const auto ground = [&](const TPoint3D& p, double range) {
    return shade(darkSquare(p.x, p.y) ? kGroundDark : kGroundLight, {0, 0, 1}, range,
                 opt.fog_distance);
  };
  const auto rows = [&](int v_begin, int v_end) {
    for (int v = v_begin; v < v_end; ++v) {
      auto* rgb = fr.image.ptr<cv::Vec3b>(v);
      auto* depth = fr.depth.ptr<float>(v);
      auto* kind = fr.kind.ptr<std::uint8_t>(v);
      for (int u = 0; u < opt.width; ++u) {
        const TPoint3D d = rayThrough(axes, opt.width, opt.height, u, v);
        double t_end = opt.max_range;
        if (d.z < 0 && o.z > world.ground_z) t_end = std::min(t_end, (world.ground_z - o.z) / d.z);
        const double t_target = rayCapsule(o, d, sample.target, sample.aim, opt.target_radius);
        t_end = std::min(t_end, t_target);
        double t_hit = kInf, t0, t1;
        // Above the field and rising, the ray meets nothing but the target.
        if (!(o.z > top && d.z >= 0) && rayBox(o, d, lo, hi, &t0, &t1) && t0 <= t_end)
          t_hit = traceField(field, cells, o, d, t0, std::min(t1, t_end));
        cv::Vec3d c;
        PixelKind k;
        double range;
        if (t_hit < kInf) {
          range = t_hit;
          const TPoint3D p = o + d * t_hit;
          Eigen::Vector3d grad;
          field.distanceAndGradient(p, &grad);
          TPoint3D n(grad.x(), grad.y(), grad.z());
          const double len = n.norm();
          n = len > 0 ? n * (1.0 / len) : TPoint3D(-d.x, -d.y, -d.z);
          if (p.z <= world.ground_z + 0.5 * g.resolution && n.z > 0.7) {
            k = PixelKind::kGround;
            c = ground(p, range);
          } else {
            k = PixelKind::kObstacle;
            c = shade(obstacleBase(p.z, world.ground_z, hi.z), n, range, opt.fog_distance);
          }
        } else if (t_target <= t_end) {
          k = PixelKind::kTarget;
          range = t_target;
          // Not faded with depth: the target stands out at any range.
          c = shade(kTargetColour, capsuleNormal(o + d * range, sample.target, sample.aim), 0,
                    opt.fog_distance);
        } else if (t_end < opt.max_range) {
          k = PixelKind::kGround;
          range = t_end;
          c = ground(o + d * range, range);
        } else {
          k = PixelKind::kSky;
          range = kInf;
          c = skyColour(d);
        }
        rgb[u] = toPixel(c);
        depth[u] = static_cast<float>(range);
        kind[u] = static_cast<std::uint8_t>(k);
      }
    }
  };
  forRowBands(opt.height, opt.threads, rows);
}

}  // namespace

OnboardFrame renderOnboardView(const OnboardWorld& world, const RunSample& sample,
                               const CameraPose& pose, const CameraOptions& camera,
                               const OnboardViewOptions& opt) {
  if (opt.renderer == OnboardRenderer::kRaster && world.mesh == nullptr)
    throw std::invalid_argument("renderOnboardView: the raster renderer needs a voxel mesh");
  if (opt.renderer == OnboardRenderer::kSphereTrace &&
      (world.field == nullptr || world.field->empty()))
    throw std::invalid_argument("renderOnboardView: empty distance field");
  if (opt.width < 8 || opt.height < 8 || opt.width > 8192 || opt.height > 8192)
    throw std::invalid_argument("renderOnboardView: image size " + std::to_string(opt.width) +
                                " x " + std::to_string(opt.height) + " is not in [8, 8192]");
  OnboardFrame fr;
  const bool planes = opt.colours == FrameColours::kYCbCrPlanes;
  if (opt.depth_and_kind || opt.renderer == OnboardRenderer::kSphereTrace) {
    fr.depth.create(opt.height, opt.width, CV_32F);
    fr.kind.create(opt.height, opt.width, CV_8U);
  }
  if (opt.renderer == OnboardRenderer::kRaster) {
    if (planes)
      fr.image.create(3 * opt.height, opt.width, CV_8U);
    else
      fr.image.create(opt.height, opt.width, CV_8UC3);
    rasterOnboardView(world, sample, pose, camera, opt, fr);
  } else {
    fr.image.create(opt.height, opt.width, CV_8UC3);
    sphereTraceOnboardView(world, sample, pose, camera, opt, fr);
    if (planes) fr.image = bgrToPlanes(fr.image);
    if (!opt.depth_and_kind) {
      fr.depth.release();
      fr.kind.release();
    }
  }
  fr.aim_pixel = projectToPixel(pose, camera, opt.width, opt.height, sample.aim);
  if (opt.overlays) drawOverlays(fr, sample, pose, camera, opt);
  return fr;
}

}  // namespace cinechaser
