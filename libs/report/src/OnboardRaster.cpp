// The onboard view's raster renderer: the voxel mesh's quads are culled by chunk and by face,
// clipped at a near plane, projected and scan-converted into a buffer of inverse depth; the
// ground plane and the sky fill the rest, the target's capsule is ray-cast over its image box, and
// every pixel is shaded once at the end.
#include <array>
#include <cstdint>
#include <vector>

#include "OnboardShading.h"

namespace cinechaser {
namespace {

using namespace onboard;

constexpr double kNear = 0.01;  // [m] near plane: nothing nearer than this to the camera is drawn

// What a pixel shows, as the raster pass leaves it; faces are kFace + 2 axis + (0: +, 1: -).
enum Material : std::uint8_t { kSky = 0, kGround, kTarget, kGroundFace, kFace };

// A point in the camera's frame: right, up, forward [m].
struct CamPoint {
  double x, y, z;
};

// A quad (or a polygon left of it by the near plane) in pixel coordinates, with its inverse
// forward depth as a function of the pixel's image-plane coordinates: 1/z = a X + b Y + c.
struct ScreenPolygon {
  std::array<double, 5> x, y;
  int n = 0;
  double a = 0, b = 0, c = 0;
  double y_min = 0, y_max = 0;
  std::uint8_t material = kFace;
};

double component(const TPoint3D& p, int axis) { return axis == 0 ? p.x : axis == 1 ? p.y : p.z; }

class Projector {
 public:
  Projector(const CameraAxes& axes, const TPoint3D& o, int width, int height, double max_range)
      : ax_(axes), o_(o), w_(width), h_(height), max_range_(max_range) {}

  CamPoint toCamera(const TPoint3D& p) const {
    const TPoint3D d = p - o_;
    return {dot(d, ax_.r), dot(d, ax_.u), dot(d, ax_.f)};
  }
  // True when the points all lie beyond one plane of the view frustum (near, far, four sides).
  bool allOutside(const CamPoint* p, int n) const {
    const auto all = [&](auto outside) {
      for (int i = 0; i < n; ++i)
        if (!outside(p[i])) return false;
      return true;
    };
    return all([&](const CamPoint& q) { return q.z < kNear; }) ||
           all([&](const CamPoint& q) { return q.z > max_range_; }) ||
           all([&](const CamPoint& q) { return q.x > q.z * ax_.tan_h; }) ||
           all([&](const CamPoint& q) { return -q.x > q.z * ax_.tan_h; }) ||
           all([&](const CamPoint& q) { return q.y > q.z * ax_.tan_v; }) ||
           all([&](const CamPoint& q) { return -q.y > q.z * ax_.tan_v; });
  }
  bool boxOutside(const TPoint3D& lo, const TPoint3D& hi) const {
    CamPoint c[8];
    for (int k = 0; k < 8; ++k)
      c[k] = toCamera({(k & 1) ? hi.x : lo.x, (k & 2) ? hi.y : lo.y, (k & 4) ? hi.z : lo.z});
    return allOutside(c, 8);
  }
  // Pixel coordinates of a point in front of the camera (pixel centres at integers).
  void project(const CamPoint& q, double* x, double* y) const {
    *x = 0.5 * (q.x / (q.z * ax_.tan_h) + 1) * w_ - 0.5;
    *y = 0.5 * (1 - q.y / (q.z * ax_.tan_v)) * h_ - 0.5;
  }

 private:
  CameraAxes ax_;
  TPoint3D o_;
  int w_, h_;
  double max_range_;
};

// The part of polygon `in` at z >= kNear (Sutherland-Hodgman); returns its vertex count.
int clipNear(const CamPoint* in, int n, CamPoint* out) {
  int m = 0;
  for (int i = 0; i < n; ++i) {
    const CamPoint &p = in[i], &q = in[(i + 1) % n];
    const bool p_in = p.z >= kNear, q_in = q.z >= kNear;
    if (p_in) out[m++] = p;
    if (p_in != q_in) {
      const double t = (kNear - p.z) / (q.z - p.z);
      out[m++] = {p.x + t * (q.x - p.x), p.y + t * (q.y - p.y), kNear};
    }
  }
  return m;
}

// The quads that face the camera and may be in view, as screen polygons.
std::vector<ScreenPolygon> visiblePolygons(const VoxelMesh& mesh, double ground_z,
                                           const Projector& proj, const CameraAxes& ax,
                                           const TPoint3D& o) {
  std::vector<ScreenPolygon> out;
  const double ground_face_z = ground_z + 0.5 * mesh.geometry.resolution;
  for (const VoxelMeshChunk& ch : mesh.chunks) {
    if (proj.boxOutside(ch.lo, ch.hi)) continue;
    for (std::size_t i = ch.begin; i < ch.end; ++i) {
      const VoxelQuad& q = mesh.quads[i];
      const int a = q.axis;
      const double plane = component(q.lo, a), offset = plane - component(o, a);
      if (q.positive ? offset >= 0 : offset <= 0) continue;  // seen from behind, or edge-on
      const int du = (a + 1) % 3;
      // Corners in order around the quad: lo, lo + du, hi, lo + dv.
      TPoint3D c1 = q.lo, c3 = q.lo;
      (du == 0 ? c1.x : du == 1 ? c1.y : c1.z) = component(q.hi, du);
      const int dv = (a + 2) % 3;
      (dv == 0 ? c3.x : dv == 1 ? c3.y : c3.z) = component(q.hi, dv);
      const CamPoint cam[4] = {proj.toCamera(q.lo), proj.toCamera(c1), proj.toCamera(q.hi),
                               proj.toCamera(c3)};
      if (proj.allOutside(cam, 4)) continue;
      CamPoint clipped[5];
      const int n = clipNear(cam, 4, clipped);
      if (n < 3) continue;
      ScreenPolygon sp;
      sp.n = n;
      sp.y_min = kInf;
      sp.y_max = -kInf;
      for (int k = 0; k < n; ++k) {
        proj.project(clipped[k], &sp.x[k], &sp.y[k]);
        sp.y_min = std::min(sp.y_min, sp.y[k]);
        sp.y_max = std::max(sp.y_max, sp.y[k]);
      }
      // On the face's plane x_a = plane: 1/z = (f_a + X r_a + Y u_a) / (plane - o_a).
      sp.a = component(ax.r, a) / offset;
      sp.b = component(ax.u, a) / offset;
      sp.c = component(ax.f, a) / offset;
      sp.material = (a == 2 && q.positive && plane <= ground_face_z)
                        ? static_cast<std::uint8_t>(kGroundFace)
                        : static_cast<std::uint8_t>(kFace + 2 * a + (q.positive ? 0 : 1));
      out.push_back(sp);
    }
  }
  return out;
}

// Pixel box [u0, u1) x [v0, v1) holding the target's capsule (the whole image when a corner of
// its bounding box is not in front of the camera).
cv::Rect targetBox(const RunSample& s, double radius, const Projector& proj, int width,
                   int height) {
  const cv::Rect all(0, 0, width, height);
  double u0 = kInf, v0 = kInf, u1 = -kInf, v1 = -kInf;
  for (int k = 0; k < 8; ++k) {
    const TPoint3D c(
        (k & 1) ? std::max(s.target.x, s.aim.x) + radius : std::min(s.target.x, s.aim.x) - radius,
        (k & 2) ? std::max(s.target.y, s.aim.y) + radius : std::min(s.target.y, s.aim.y) - radius,
        (k & 4) ? std::max(s.target.z, s.aim.z) + radius : std::min(s.target.z, s.aim.z) - radius);
    const CamPoint q = proj.toCamera(c);
    if (q.z < kNear) return all;
    double x, y;
    proj.project(q, &x, &y);
    u0 = std::min(u0, x), v0 = std::min(v0, y), u1 = std::max(u1, x), v1 = std::max(v1, y);
  }
  const auto clampTo = [](double v, int hi) {
    return static_cast<int>(std::clamp(v, 0.0, static_cast<double>(hi)));
  };
  const int x0 = clampTo(std::floor(u0), width), x1 = clampTo(std::ceil(u1) + 1, width),
            y0 = clampTo(std::floor(v0), height), y1 = clampTo(std::ceil(v1) + 1, height);
  return cv::Rect(x0, y0, x1 - x0, y1 - y0);
}

// Colours in single precision (BGR), for the shading pass.
struct Rgb {
  float b, g, r;
};
Rgb toRgb(const cv::Vec3d& c) {
  return {static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2])};
}
Rgb scaled(const Rgb& c, float s) { return {c.b * s, c.g * s, c.r * s}; }
Rgb mixRgb(const Rgb& a, const Rgb& b, float s) {
  return {a.b + (b.b - a.b) * s, a.g + (b.g - a.g) * s, a.r + (b.r - a.r) * s};
}
// Rounded to the nearest of 0..255: every colour here is a mix of the palette's, all in [0, 235].
cv::Vec3b rgbOf(const Rgb& c) {
  const auto q = [](float x) { return static_cast<uchar>(x + 0.5f); };
  return {q(c.b), q(c.g), q(c.r)};
}
bool darkSquareF(float x, float y) {
  const auto fl = [](float t) {
    const auto i = static_cast<int>(t);
    return i - (t < static_cast<float>(i));
  };
  return (fl(x) + fl(y)) & 1;
}
constexpr float kInfF = std::numeric_limits<float>::infinity();

// The fog 1 - exp(-x) for x >= 0, to about 1e-5: exp(-x) as (exp(-x / 64))^64 with a cubic for
// the inner exponential (cheaper than std::exp, and no table).
float hazeOf(float x) {
  const float y = std::min(x, 16.0f) * (1.0f / 64);
  float e = 1 - y * (1 - y * (0.5f - y * (1.0f / 6)));
  for (int k = 0; k < 6; ++k) e *= e;
  return 1 - e;
}

struct FloatAxes {
  explicit FloatAxes(const CameraAxes& a)
      : f{static_cast<float>(a.f.x), static_cast<float>(a.f.y), static_cast<float>(a.f.z)},
        u{static_cast<float>(a.u.x), static_cast<float>(a.u.y), static_cast<float>(a.u.z)} {}
  float f[3], u[3];
};

// |f + X r + Y u| per pixel, the same for every pose of a camera: kept per thread for the last
// image size and field of view.
const std::vector<float>& rayLengths(const CameraAxes& ax, int W, int H) {
  thread_local std::vector<float> lens;
  thread_local int w = 0, h = 0;
  thread_local double tan_h = 0, tan_v = 0;
  if (w != W || h != H || tan_h != ax.tan_h || tan_v != ax.tan_v) {
    lens.resize(static_cast<std::size_t>(W) * H);
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) {
        const double x = columnX(ax, W, u), y = rowY(ax, H, v);
        lens[static_cast<std::size_t>(v) * W + u] =
            static_cast<float>(std::sqrt(1 + x * x + y * y));
      }
    w = W, h = H, tan_h = ax.tan_h, tan_v = ax.tan_v;
  }
  return lens;
}

}  // namespace

void rasterOnboardView(const OnboardWorld& world, const RunSample& sample, const CameraPose& pose,
                       const CameraOptions& camera, const OnboardViewOptions& opt,
                       OnboardFrame& fr) {
  const VoxelMesh& mesh = *world.mesh;
  const int W = opt.width, H = opt.height;
  const CameraAxes ax = cameraAxes(pose, camera);
  const TPoint3D& o = pose.position;
  const Projector proj(ax, o, W, H, opt.max_range);
  const std::vector<ScreenPolygon> polygons = visiblePolygons(mesh, world.ground_z, proj, ax, o);
  const cv::Rect target_box = targetBox(sample, opt.target_radius, proj, W, H);
  const double top_z = mesh.geometry.empty() ? world.ground_z : mesh.geometry.max().z;

  std::vector<double> X(W), Y(H);
  std::vector<float> Xf(W);
  for (int u = 0; u < W; ++u) {
    X[u] = columnX(ax, W, u);
    Xf[u] = static_cast<float>(X[u]);
  }
  for (int v = 0; v < H; ++v) Y[v] = rowY(ax, H, v);
  // The lit colours of the ground and the light of each face orientation.
  const auto inv_fog_distance = static_cast<float>(1 / opt.fog_distance);
  std::array<float, 6> face_light;
  for (int f = 0; f < 6; ++f) {
    TPoint3D n(0, 0, 0);
    (f / 2 == 0 ? n.x : f / 2 == 1 ? n.y : n.z) = (f % 2 == 0) ? 1 : -1;
    face_light[f] = static_cast<float>(sunLight(n));
  }
  const auto up_light = static_cast<float>(sunLight({0, 0, 1}));
  const Rgb ground_light = scaled(toRgb(kGroundLight), up_light),
            ground_dark = scaled(toRgb(kGroundDark), up_light);
  const Rgb kHorizon = toRgb(kSkyHorizon), kZenith = toRgb(kSkyZenith), kLow = toRgb(kObstacleLow),
            kHigh = toRgb(kObstacleHigh);
  const FloatAxes fax(ax);
  std::vector<float> rx(W), ry(W);
  for (int u = 0; u < W; ++u) {
    rx[u] = static_cast<float>(ax.r.x * X[u]);
    ry[u] = static_cast<float>(ax.r.y * X[u]);
  }
  const auto ox = static_cast<float>(o.x), oy = static_cast<float>(o.y),
             oz = static_cast<float>(o.z), ground_z = static_cast<float>(world.ground_z),
             max_range = static_cast<float>(opt.max_range),
             inv_height = static_cast<float>(1 / std::max(1.0, top_z - world.ground_z));
  const std::vector<float>& lens = rayLengths(ax, W, H);
  // Inverse forward depth and material per pixel, every entry written below; kept per thread.
  // (The band threads use these through references: a thread_local named there is their own.)
  thread_local std::vector<float> inv_depth_buffer;
  thread_local std::vector<std::uint8_t> material_buffer;
  std::vector<float>& inv_depth = inv_depth_buffer;
  std::vector<std::uint8_t>& material = material_buffer;
  inv_depth.resize(static_cast<std::size_t>(W) * H);
  material.resize(inv_depth.size());

  const auto rows = [&](int v_begin, int v_end) {
    // The ground plane, seen when the camera is above it and the ray descends.
    for (int v = v_begin; v < v_end; ++v) {
      const double dz = ax.f.z + Y[v] * ax.u.z;  // the ray's rise (r has no z)
      const double inv = o.z > world.ground_z && dz < 0 ? dz / (world.ground_z - o.z) : 0;
      std::fill_n(&inv_depth[static_cast<std::size_t>(v) * W], W, static_cast<float>(inv));
      std::fill_n(&material[static_cast<std::size_t>(v) * W], W, inv > 0 ? kGround : kSky);
    }
    // The faces, nearest wins (a larger inverse depth).
    for (const ScreenPolygon& sp : polygons) {
      const int r0 = std::max(v_begin, static_cast<int>(std::ceil(sp.y_min)));
      const int r1 = std::min(v_end, static_cast<int>(std::ceil(sp.y_max)));
      for (int v = r0; v < r1; ++v) {
        double xl = kInf, xr = -kInf;
        for (int k = 0; k < sp.n; ++k) {
          const int k1 = k + 1 == sp.n ? 0 : k + 1;
          const double y0 = sp.y[k], y1 = sp.y[k1];
          if ((y0 <= v && v < y1) || (y1 <= v && v < y0)) {
            const double x = sp.x[k] + (v - y0) * (sp.x[k1] - sp.x[k]) / (y1 - y0);
            xl = std::min(xl, x);
            xr = std::max(xr, x);
          }
        }
        if (!(xl < xr)) continue;
        // Columns whose centres lie in [xl, xr).
        const int c0 = static_cast<int>(std::ceil(std::clamp(xl, 0.0, static_cast<double>(W))));
        const int c1 = static_cast<int>(std::ceil(std::clamp(xr, 0.0, static_cast<double>(W))));
        const auto row = static_cast<float>(sp.b * Y[v] + sp.c), a = static_cast<float>(sp.a);
        float* depth = &inv_depth[static_cast<std::size_t>(v) * W];
        std::uint8_t* mat = &material[static_cast<std::size_t>(v) * W];
        for (int u = c0; u < c1; ++u) {
          const float inv = a * Xf[u] + row;
          if (inv > depth[u]) {
            depth[u] = inv;
            mat[u] = sp.material;
          }
        }
      }
    }
    // The target's capsule, where nothing nearer hides it.
    for (int v = std::max(v_begin, target_box.y); v < std::min(v_end, target_box.br().y); ++v) {
      for (int u = target_box.x; u < target_box.br().x; ++u) {
        const TPoint3D d0 = ax.f + ax.r * X[u] + ax.u * Y[v];
        const double len = d0.norm();
        const double t =
            rayCapsule(o, d0 * (1.0 / len), sample.target, sample.aim, opt.target_radius);
        const std::size_t idx = static_cast<std::size_t>(v) * W + u;
        const double range = inv_depth[idx] > 0 ? len / inv_depth[idx] : kInf;
        if (t <= opt.max_range && t < range) {
          inv_depth[idx] = static_cast<float>(len / t);
          material[idx] = kTarget;
        }
      }
    }
    // Shading, once per pixel, in single precision: lit colour faded towards the horizon.
    for (int v = v_begin; v < v_end; ++v) {
      auto* rgb = fr.image.ptr<cv::Vec3b>(v);
      auto* depth = fr.depth.ptr<float>(v);
      auto* kind = fr.kind.ptr<std::uint8_t>(v);
      const auto fy = static_cast<float>(Y[v]);
      const float dir_x = fax.f[0] + fax.u[0] * fy, dir_y = fax.f[1] + fax.u[1] * fy,
                  dir_z = fax.f[2] + fax.u[2] * fy;  // r has no z
      const float* inv_row = &inv_depth[static_cast<std::size_t>(v) * W];
      const std::uint8_t* material_row = &material[static_cast<std::size_t>(v) * W];
      const float* len_row = &lens[static_cast<std::size_t>(v) * W];
      for (int u = 0; u < W; ++u) {
        const float len = len_row[u];
        const std::uint8_t m = material_row[u];
        const float z = m != kSky ? 1.0f / inv_row[u] : kInfF;
        const float range = z * len;
        if (m == kSky || (range > max_range && m != kTarget)) {
          rgb[u] = rgbOf(mixRgb(kHorizon, kZenith, std::clamp(dir_z / len, 0.0f, 1.0f)));
          depth[u] = kInfF;
          kind[u] = static_cast<std::uint8_t>(PixelKind::kSky);
          continue;
        }
        depth[u] = range;
        if (m == kTarget) {
          const TPoint3D d0 = ax.f + ax.r * X[u] + ax.u * Y[v];
          const TPoint3D p = o + d0 * static_cast<double>(z);
          rgb[u] = toPixel(
              fogged(kTargetColour, sunLight(capsuleNormal(p, sample.target, sample.aim)), 0));
          kind[u] = static_cast<std::uint8_t>(PixelKind::kTarget);
          continue;
        }
        const float haze = hazeOf(range * inv_fog_distance);
        if (m == kGround || m == kGroundFace) {
          const float px = ox + (dir_x + rx[u]) * z, py = oy + (dir_y + ry[u]) * z;
          rgb[u] = rgbOf(mixRgb(darkSquareF(px, py) ? ground_dark : ground_light, kHorizon, haze));
          kind[u] = static_cast<std::uint8_t>(PixelKind::kGround);
        } else {
          const float h = std::clamp((oz + dir_z * z - ground_z) * inv_height, 0.0f, 1.0f);
          const float light = face_light[m - kFace];
          const Rgb lit = {(kLow.b + (kHigh.b - kLow.b) * h) * light,
                           (kLow.g + (kHigh.g - kLow.g) * h) * light,
                           (kLow.r + (kHigh.r - kLow.r) * h) * light};
          rgb[u] = rgbOf(mixRgb(lit, kHorizon, haze));
          kind[u] = static_cast<std::uint8_t>(PixelKind::kObstacle);
        }
      }
    }
  };
  forRowBands(H, opt.threads, rows);
}

}  // namespace cinechaser
