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

// floor(t) for |t| < 2^31, in operations that vectorise.
int floorToInt(float t) {
  const auto i = static_cast<int>(t);
  return i - static_cast<int>(t < static_cast<float>(i));
}
constexpr float kInfF = std::numeric_limits<float>::infinity();
// [m] the forward depth the sky's pixels are given where a finite one is needed (the ground's
// square and the height, both unused there, are then within int range).
constexpr float kFarZ = 1e6f;

constexpr int kSkySteps = 256;         // the sky's colour by elevation, in steps of 1/256
constexpr double kFogStepM = 0.05;     // [m] the fog's table, by range
constexpr int kMaxFogSteps = 1 << 16;  // (coarser steps for a max_range over 3.2 km)

// What the shading reads per pixel that depends on the options and the palette, not on the
// pose: the fog by range in steps of kFogStepM (what is kept of a colour, and the horizon's part
// added, per channel), the ground's two squares fogged, the sky by elevation. Kept per thread for
// the last max_range and fog_distance.
struct ShadingTables {
  double max_range = -1, fog_distance = -1;
  float fog_scale = 0;                             // [1/m] fog step of a range
  std::vector<float> keep;                         // 1 - fog
  std::vector<std::array<float, 3>> horizon_part;  // the horizon's colour times the fog
  std::array<std::vector<cv::Vec3b>, 2> ground;    // light, dark square
  std::vector<cv::Vec3b> sky;                      // by elevation
};

const ShadingTables& shadingTables(const OnboardViewOptions& opt) {
  thread_local ShadingTables t;
  if (t.max_range == opt.max_range && t.fog_distance == opt.fog_distance) return t;
  const int steps = static_cast<int>(
      std::clamp(std::ceil(opt.max_range / kFogStepM), 1.0, static_cast<double>(kMaxFogSteps)));
  t.fog_scale = static_cast<float>(steps / opt.max_range);
  t.keep.resize(steps + 1);
  t.horizon_part.resize(steps + 1);
  const double up_light = sunLight({0, 0, 1});
  for (auto& g : t.ground) g.resize(steps + 1);
  for (int q = 0; q <= steps; ++q) {
    const double range = (q + 0.5) * opt.max_range / steps;  // the step's middle
    const double fog = 1 - std::exp(-range / opt.fog_distance);
    t.keep[q] = static_cast<float>(1 - fog);
    for (int k = 0; k < 3; ++k) t.horizon_part[q][k] = static_cast<float>(kSkyHorizon[k] * fog);
    t.ground[0][q] = toPixel(fogged(kGroundLight, up_light, fog));
    t.ground[1][q] = toPixel(fogged(kGroundDark, up_light, fog));
  }
  t.sky.resize(kSkySteps + 1);
  for (int q = 0; q <= kSkySteps; ++q)
    t.sky[q] = toPixel(mix(kSkyHorizon, kSkyZenith, static_cast<double>(q) / kSkySteps));
  t.max_range = opt.max_range;
  t.fog_distance = opt.fog_distance;
  return t;
}

// What a row of pixels is shaded from, beyond its buffers: the camera's centre, the ground's
// height, the row's ray direction less its right component, the range limits and scales.
struct RowGeometry {
  float ox, oy, oz, ground_z, dir_x, dir_y, dir_z, max_range, inv_height, fog_scale;
};

// For every pixel of a row, whatever it shows, what its colour is looked up by: forward depth,
// range, height over the ground (0..1 of the map's), fog step, the ground's square, the sky's
// elevation step. Loops without branches, which the compiler vectorises.
void rowLookups(const RowGeometry& g, int W, const float* inv, const float* len,
                const float* inv_len, const float* rx, const float* ry, float* zs, float* ranges,
                float* heights, int* fog_steps, int* squares, int* sky_steps) {
  const RowGeometry c = g;  // by value: no store below may alias it
  for (int u = 0; u < W; ++u) {
    const float z = 1.0f / inv[u];  // +inf for the sky
    zs[u] = z;
    ranges[u] = z * len[u];
  }
  // By value, not std::min and std::clamp (their references would be branches).
  const auto lesser = [](float x, float y) { return x < y ? x : y; };
  const auto unit = [](float x) {
    const float above = x < 0.0f ? 0.0f : x;
    return above > 1.0f ? 1.0f : above;
  };
  for (int u = 0; u < W; ++u) {
    const float z = lesser(zs[u], kFarZ);
    const float px = c.ox + (c.dir_x + rx[u]) * z, py = c.oy + (c.dir_y + ry[u]) * z;
    squares[u] = (floorToInt(px) + floorToInt(py)) & 1;
    heights[u] = unit((c.oz + c.dir_z * z - c.ground_z) * c.inv_height);
  }
  // (Loops apart and the sky's step clamped as an int: otherwise GCC 12 leaves them scalar.)
  for (int u = 0; u < W; ++u)
    fog_steps[u] = static_cast<int>(lesser(ranges[u], c.max_range) * c.fog_scale);
  for (int u = 0; u < W; ++u) {
    const float e = c.dir_z * inv_len[u] * static_cast<float>(kSkySteps) + 0.5f;
    const auto step = static_cast<int>(e > 0.0f ? e : 0.0f);
    sky_steps[u] = step < kSkySteps ? step : kSkySteps;
  }
}

struct FloatAxes {
  explicit FloatAxes(const CameraAxes& a)
      : f{static_cast<float>(a.f.x), static_cast<float>(a.f.y), static_cast<float>(a.f.z)},
        u{static_cast<float>(a.u.x), static_cast<float>(a.u.y), static_cast<float>(a.u.z)} {}
  float f[3], u[3];
};

// |f + X r + Y u| per pixel and its inverse, the same for every pose of a camera: kept per
// thread for the last image size and field of view.
struct RayLengths {
  std::vector<float> len, inv_len;
};
const RayLengths& rayLengths(const CameraAxes& ax, int W, int H) {
  thread_local RayLengths lens;
  thread_local int w = 0, h = 0;
  thread_local double tan_h = 0, tan_v = 0;
  if (w != W || h != H || tan_h != ax.tan_h || tan_v != ax.tan_v) {
    lens.len.resize(static_cast<std::size_t>(W) * H);
    lens.inv_len.resize(lens.len.size());
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) {
        const double x = columnX(ax, W, u), y = rowY(ax, H, v);
        const double len = std::sqrt(1 + x * x + y * y);
        lens.len[static_cast<std::size_t>(v) * W + u] = static_cast<float>(len);
        lens.inv_len[static_cast<std::size_t>(v) * W + u] = static_cast<float>(1 / len);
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
  // Each face orientation's colour at the ground (low) and its change to the map's top (rise).
  std::array<std::array<float, 3>, 6> face_low, face_rise;
  for (int f = 0; f < 6; ++f) {
    TPoint3D n(0, 0, 0);
    (f / 2 == 0 ? n.x : f / 2 == 1 ? n.y : n.z) = (f % 2 == 0) ? 1 : -1;
    const double light = sunLight(n);
    for (int k = 0; k < 3; ++k) {
      face_low[f][k] = static_cast<float>(kObstacleLow[k] * light);
      face_rise[f][k] = static_cast<float>((kObstacleHigh[k] - kObstacleLow[k]) * light);
    }
  }
  const ShadingTables& tables = shadingTables(opt);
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
  const RayLengths& lens = rayLengths(ax, W, H);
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
    // Shading, once per pixel, from the tables: lit colour faded towards the horizon.
    thread_local std::vector<float> scratch;
    thread_local std::vector<int> steps;
    scratch.resize(3 * static_cast<std::size_t>(W));
    steps.resize(scratch.size());
    const float fog_scale = tables.fog_scale;
    for (int v = v_begin; v < v_end; ++v) {
      auto* rgb = fr.image.ptr<cv::Vec3b>(v);
      auto* depth = fr.depth.ptr<float>(v);
      auto* kind = fr.kind.ptr<std::uint8_t>(v);
      const auto fy = static_cast<float>(Y[v]);
      const float dir_x = fax.f[0] + fax.u[0] * fy, dir_y = fax.f[1] + fax.u[1] * fy,
                  dir_z = fax.f[2] + fax.u[2] * fy;  // r has no z
      const std::size_t row = static_cast<std::size_t>(v) * W;
      const float* inv_row = &inv_depth[row];
      const std::uint8_t* material_row = &material[row];
      const float* len_row = &lens.len[row];
      const float* inv_len_row = &lens.inv_len[row];
      // What each pixel's colour is looked up by, for every pixel whatever it shows (loops the
      // compiler vectorises): forward depth, range, fog step, the ground's square, the height
      // over the ground, the sky's elevation step.
      float* zs = &scratch[0];
      float* ranges = &scratch[W];
      float* heights = &scratch[2 * W];
      int* fog_steps = &steps[0];
      int* squares = &steps[W];
      int* sky_steps = &steps[2 * W];
      const RowGeometry geometry{ox,    oy,    oz,        ground_z,   dir_x,
                                 dir_y, dir_z, max_range, inv_height, fog_scale};
      rowLookups(geometry, W, inv_row, len_row, inv_len_row, rx.data(), ry.data(), zs, ranges,
                 heights, fog_steps, squares, sky_steps);
      for (int u = 0; u < W; ++u) {
        const std::uint8_t m = material_row[u];
        const float range = ranges[u];
        if (m == kSky || (range > max_range && m != kTarget)) {
          rgb[u] = tables.sky[sky_steps[u]];
          depth[u] = kInfF;
          kind[u] = static_cast<std::uint8_t>(PixelKind::kSky);
          continue;
        }
        depth[u] = range;
        if (m == kTarget) {
          const TPoint3D d0 = ax.f + ax.r * X[u] + ax.u * Y[v];
          const TPoint3D p = o + d0 * static_cast<double>(zs[u]);
          rgb[u] = toPixel(
              fogged(kTargetColour, sunLight(capsuleNormal(p, sample.target, sample.aim)), 0));
          kind[u] = static_cast<std::uint8_t>(PixelKind::kTarget);
          continue;
        }
        const int q = fog_steps[u];
        if (m == kGround || m == kGroundFace) {
          rgb[u] = tables.ground[squares[u]][q];
          kind[u] = static_cast<std::uint8_t>(PixelKind::kGround);
        } else {
          const float h = heights[u];
          const float keep = tables.keep[q];
          const std::array<float, 3>&low = face_low[m - kFace], &rise = face_rise[m - kFace],
                                  &add = tables.horizon_part[q];
          const auto channel = [&](int k) {
            return static_cast<uchar>((low[k] + rise[k] * h) * keep + add[k] + 0.5f);
          };
          rgb[u] = {channel(0), channel(1), channel(2)};
          kind[u] = static_cast<std::uint8_t>(PixelKind::kObstacle);
        }
      }
    }
  };
  forRowBands(H, opt.threads, rows);
}

}  // namespace cinechaser
