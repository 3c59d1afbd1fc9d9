// The onboard view's raster renderer: the voxel mesh's quads are culled by chunk and by face,
// clipped at a near plane, projected and scan-converted into a buffer of depth keys (inverse
// depth and material in one word); the ground plane and the sky fill the rest, the target's
// capsule is ray-cast over its image box, and every pixel is shaded once at the end.
#include <array>
#include <cstdint>
#include <cstring>
#include <vector>

#include "OnboardShading.h"
#include "VectorClones.h"

namespace cinechaser {
namespace {

using namespace onboard;

// The loops that shade and depth-test rows are compiled for AVX2 and for any x86-64
// (CINECHASER_VECTOR_CLONES).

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
  // The same for image-plane coordinates (X, Y) = (x / z, y / z) (rows grow downwards).
  void imageToPixel(double X, double Y, double* x, double* y) const {
    *x = 0.5 * (X / ax_.tan_h + 1) * w_ - 0.5;
    *y = 0.5 * (1 - Y / ax_.tan_v) * h_ - 0.5;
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
      const double plane = q.lo[a], offset = plane - o[a];
      if (q.positive ? offset >= 0 : offset <= 0) continue;  // seen from behind, or edge-on
      const int du = (a + 1) % 3;
      // Corners in order around the quad: lo, lo + du, hi, lo + dv.
      TPoint3D c1 = q.lo, c3 = q.lo;
      c1[du] = q.hi[du];
      const int dv = (a + 2) % 3;
      c3[dv] = q.hi[dv];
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
      sp.a = ax.r[a] / offset;
      sp.b = ax.u[a] / offset;
      sp.c = ax.f[a] / offset;
      sp.material = (a == 2 && q.positive && plane <= ground_face_z)
                        ? static_cast<std::uint8_t>(kGroundFace)
                        : static_cast<std::uint8_t>(kFace + 2 * a + (q.positive ? 0 : 1));
      out.push_back(sp);
    }
  }
  return out;
}

// A pixel's depth key: its inverse forward depth (a float >= 0, 0 for the sky) with the low
// kMaterialBits of its bits replaced by its material. Keys of non-negative floats compare as
// ints as their floats do, so the nearest surface holds the largest key; of two surfaces within
// 2^-(23 - kMaterialBits) of each other in inverse depth the larger material is kept (whatever
// the order they are drawn in). The sky's key is 0.
constexpr int kMaterialBits = 4;
constexpr std::int32_t kMaterialMask = (1 << kMaterialBits) - 1;
static_assert(kFace + 5 <= kMaterialMask, "every material fits in the key's low bits");

std::int32_t depthKey(float inv_depth, std::uint8_t material) {
  std::int32_t bits;
  std::memcpy(&bits, &inv_depth, sizeof bits);
  return (bits & ~kMaterialMask) | material;
}
float keyInverseDepth(std::int32_t key) {
  const std::int32_t bits = key & ~kMaterialMask;
  float inv;
  std::memcpy(&inv, &bits, sizeof inv);
  return inv;
}
std::uint8_t keyMaterial(std::int32_t key) {
  return static_cast<std::uint8_t>(key & kMaterialMask);
}

// Eight lanes of floats and of ints (GCC's vector extensions: one AVX2 register, or two SSE2
// ones).
typedef float Floats8 __attribute__((vector_size(32)));
typedef std::int32_t Ints8 __attribute__((vector_size(32)));
constexpr int kLanes = 8;

// Over columns [c0, c1) of a row, the plane of inverse depth a X + row with its material where it
// is nearer than what `keys` holds (the larger key). Whole groups of eight columns from c0 rounded
// down to a multiple of eight, the columns outside [c0, c1) masked (their keys kept): `keys` and X
// must hold c1 rounded up to a multiple of eight.
CINECHASER_VECTOR_CLONES void depthTestSpan(float a, float row, const float* X, int c0, int c1,
                                            std::uint8_t material, std::int32_t* keys) {
  const Ints8 lane = {0, 1, 2, 3, 4, 5, 6, 7};
  const Ints8 m = Ints8{} + static_cast<std::int32_t>(material);
  for (int u0 = c0 & ~(kLanes - 1); u0 < c1; u0 += kLanes) {
    Floats8 x;
    std::memcpy(&x, X + u0, sizeof x);
    const Floats8 inv = a * x + row;
    Ints8 bits, held;
    std::memcpy(&bits, &inv, sizeof bits);
    std::memcpy(&held, keys + u0, sizeof held);
    const Ints8 u = lane + u0;
    const Ints8 key = (u >= c0) & (u < c1) & ((bits & ~kMaterialMask) | m);
    const Ints8 kept = key > held ? key : held;
    std::memcpy(keys + u0, &kept, sizeof kept);
  }
}

// keys[0, n) = key, n a multiple of eight.
CINECHASER_VECTOR_CLONES void fillKeys(std::int32_t* keys, int n, std::int32_t key) {
  const Ints8 k = Ints8{} + key;
  int u = 0;
  for (; u + 4 * kLanes <= n; u += 4 * kLanes)
    for (int j = 0; j < 4; ++j) std::memcpy(keys + u + j * kLanes, &k, sizeof k);
  for (; u < n; u += kLanes) std::memcpy(keys + u, &k, sizeof k);
}

// Where the target's capsule may show: the pixel box [u0, u1) x [v0, v1) holding it (the whole
// image when one of its end spheres is not wholly in front of the camera). The capsule is the
// convex hull of its two end spheres, so its image is the convex hull of theirs, whose bounding
// box is the union of the two spheres' image boxes; each of those is exact (the image-plane
// coordinates of the sphere's tangent planes through the camera's centre).
cv::Rect targetBox(const RunSample& s, double radius, const Projector& proj, int width,
                   int height) {
  const cv::Rect all(0, 0, width, height);
  double u0 = kInf, v0 = kInf, u1 = -kInf, v1 = -kInf;
  for (const TPoint3D& centre : {s.target, s.aim}) {
    const CamPoint c = proj.toCamera(centre);
    if (c.z - radius < kNear) return all;
    // The image-plane extents along one axis of a sphere at (a, z) (a: its right or up
    // coordinate): the roots X of (z^2 - r^2) X^2 - 2 a z X + a^2 - r^2 = 0.
    const double r2 = radius * radius, den = c.z * c.z - r2;
    const auto extent = [&](double a, double* lo, double* hi) {
      const double h = radius * std::sqrt(a * a + den);
      *lo = (a * c.z - h) / den;
      *hi = (a * c.z + h) / den;
    };
    double x_lo, x_hi, y_lo, y_hi;
    extent(c.x, &x_lo, &x_hi);
    extent(c.y, &y_lo, &y_hi);
    double left, top, right, bottom;
    proj.imageToPixel(x_lo, y_hi, &left, &top);
    proj.imageToPixel(x_hi, y_lo, &right, &bottom);
    u0 = std::min(u0, left), u1 = std::max(u1, right);
    v0 = std::min(v0, top), v1 = std::max(v1, bottom);
  }
  const auto clampTo = [](double v, int hi) {
    return static_cast<int>(std::clamp(v, 0.0, static_cast<double>(hi)));
  };
  const int x0 = clampTo(std::floor(u0), width), x1 = clampTo(std::ceil(u1) + 1, width),
            y0 = clampTo(std::floor(v0), height), y1 = clampTo(std::ceil(v1) + 1, height);
  return cv::Rect(x0, y0, x1 - x0, y1 - y0);
}

constexpr float kInfF = std::numeric_limits<float>::infinity();
// [m] the forward depth the sky's pixels are given where a finite one is needed (the ground's
// square and the height, both unused there, are then within int range).
constexpr float kFarZ = 1e6f;

// A row's colour levels and kinds as ints (each W long).
struct RowScratch {
  std::vector<std::int32_t> colour[3], kind;
  void resize(int W) {
    for (auto* v : {&colour[0], &colour[1], &colour[2], &kind}) v->resize(W);
  }
};

// What a pixel's lit colour is looked up by: its ground square (0 light, 1 dark) on the ground,
// else 2 + its face's orientation (the sky's and the target's entries are never shown).
constexpr int kShadeEntries = 8;
int shadeEntry(int material) {
  return material == kGround || material == kGroundFace ? 0 : (material - 2) & 7;
}

// The shading's tables by shade entry, per channel of the frame's colours (BGR, or Y, Cb, Cr
// less their offsets): the lit colour less the horizon's and its rise with the height over the
// ground (base colour low + rise x height, times the light; the ground's squares: rise 0), so
// that a surface's colour faded by `keep` is horizon + keep (lit_low + lit_rise x height); the
// horizon's colour plus what each channel's level adds to its value (the offset of Cb and Cr,
// and a half for the rounding), and the zenith's difference to the horizon. The shading is
// linear in the colour, so it is the same in either.
struct Palette {
  alignas(32) float lit_low[3][kShadeEntries];
  alignas(32) float lit_rise[3][kShadeEntries];
  float horizon_level[3], zenith_rise[3];
};

// The linear part of the conversion to YCbCr (no offsets).
cv::Vec3d yccLinear(const cv::Vec3d& bgr) { return toYCbCr(bgr) - toYCbCr({0, 0, 0}); }

Palette palette(FrameColours colours) {
  const bool ycc = colours == FrameColours::kYCbCrPlanes;
  const auto linear = [&](const cv::Vec3d& bgr) { return ycc ? yccLinear(bgr) : bgr; };
  cv::Vec3d low[kShadeEntries], rise[kShadeEntries];
  double light[kShadeEntries];
  for (int sq = 0; sq < 2; ++sq) {
    low[sq] = sq == 0 ? kGroundLight : kGroundDark;
    rise[sq] = {0, 0, 0};
    light[sq] = sunLight({0, 0, 1});
  }
  for (int f = 0; f < 6; ++f) {
    const int e = shadeEntry(kFace + f);
    low[e] = kObstacleLow;
    rise[e] = kObstacleHigh - kObstacleLow;
    TPoint3D n(0, 0, 0);
    n[f / 2] = (f % 2 == 0) ? 1 : -1;
    light[e] = sunLight(n);
  }
  const cv::Vec3d horizon = linear(kSkyHorizon), zenith_rise = linear(kSkyZenith - kSkyHorizon),
                  offset = ycc ? toYCbCr({0, 0, 0}) : cv::Vec3d(0, 0, 0);
  Palette p{};
  for (int e = 0; e < kShadeEntries; ++e) {
    const cv::Vec3d lit_low = linear(low[e]) * light[e] - horizon,
                    lit_rise = linear(rise[e]) * light[e];
    for (int k = 0; k < 3; ++k) {
      p.lit_low[k][e] = static_cast<float>(lit_low[k]);
      p.lit_rise[k][e] = static_cast<float>(lit_rise[k]);
    }
  }
  for (int k = 0; k < 3; ++k) {
    p.horizon_level[k] = static_cast<float>(horizon[k] + offset[k] + 0.5);
    p.zenith_rise[k] = static_cast<float>(zenith_rise[k]);
  }
  return p;
}

// What a row of pixels is shaded from, beyond its buffers: the camera's centre, the ground's
// height, the row's ray direction less its right component, the range limit, the map's height
// and the fog's distance (inverses).
struct RowGeometry {
  float ox, oy, oz, ground_z, dir_x, dir_y, dir_z, max_range, inv_height, inv_fog_distance;
};

// out = table[i] lane by lane (i in [0, kShadeEntries)).
inline void lookup(const Floats8& table, const Ints8& i, Floats8& out) {
#if defined(__GNUC__) && !defined(__clang__)
  out = __builtin_shuffle(table, i);
#else
  for (int l = 0; l < kLanes; ++l) out[l] = table[i[l]];
#endif
}

// Shades a row of the raster's depth keys (inverse forward depth and material per pixel) into
// planar colour channels, range and kind, for every pixel whatever it shows (the target's pixels
// are coloured apart): the lit colour faded towards the horizon by exp(-range / fog distance),
// or the sky's. Eight pixels at a time in one pass (the last eight overlap the previous ones when
// the width is not a multiple of eight); a row that shows only sky (`sky_only`: every key 0) is
// given the sky's colour alone.
CINECHASER_VECTOR_CLONES void shadeRow(const RowGeometry& g, const Palette& p, int W,
                                       const std::int32_t* keys, bool sky_only, const float* len,
                                       const float* inv_len, const float* rx, const float* ry,
                                       RowScratch& scratch, std::uint8_t* const out[3],
                                       float* depth, std::uint8_t* kind) {
  if (sky_only) {  // its colour, as below
    for (int k = 0; k < 3; ++k)
      for (int u = 0; u < W; ++u) {
        const float e = g.dir_z * inv_len[u];
        const float colour = p.horizon_level[k] + p.zenith_rise[k] * (e > 0.0f ? e : 0.0f);
        out[k][u] = static_cast<std::uint8_t>(static_cast<int>(colour));
      }
    if (depth) std::fill_n(depth, W, kInfF);
    if (kind) std::fill_n(kind, W, static_cast<std::uint8_t>(PixelKind::kSky));
    return;
  }
  const Floats8 zero = {}, one = zero + 1.0f, half = zero + 0.5f, far_z = zero + kFarZ,
                inf = zero + kInfF, fog_cap = zero + 16.0f;
  const Floats8 ox = zero + g.ox, oy = zero + g.oy, oz = zero + g.oz, ground_z = zero + g.ground_z,
                dir_x = zero + g.dir_x, dir_y = zero + g.dir_y, dir_z = zero + g.dir_z,
                max_range = zero + g.max_range, inv_height = zero + g.inv_height,
                inv_fog = zero + g.inv_fog_distance;
  const Ints8 izero = {}, material_mask = izero + kMaterialMask,
              sky_m = izero + static_cast<int>(kSky), ground_m = izero + static_cast<int>(kGround),
              ground_face_m = izero + static_cast<int>(kGroundFace),
              target_m = izero + static_cast<int>(kTarget),
              kind_sky = izero + static_cast<int>(PixelKind::kSky),
              kind_ground = izero + static_cast<int>(PixelKind::kGround),
              kind_target = izero + static_cast<int>(PixelKind::kTarget),
              kind_obstacle = izero + static_cast<int>(PixelKind::kObstacle);
  // Colour levels and kinds narrowed to bytes in loops of their own (GCC 12 leaves the
  // conversions of byte vectors scalar).
  scratch.resize(W);
  // The palette and the rows of levels held in locals: read once, not again for every eight
  // pixels (the stores below, byte copies, could alias them).
  Floats8 low_table[3], rise_table[3], horizon[3], zenith[3];
  std::int32_t* levels_row[3];
  for (int k = 0; k < 3; ++k) {
    std::memcpy(&low_table[k], p.lit_low[k], sizeof low_table[k]);
    std::memcpy(&rise_table[k], p.lit_rise[k], sizeof rise_table[k]);
    horizon[k] = zero + p.horizon_level[k];
    zenith[k] = zero + p.zenith_rise[k];
    levels_row[k] = scratch.colour[k].data();
  }
  for (int u0 = 0; u0 < W; u0 += kLanes) {
    const int u = std::min(u0, W - kLanes);
    Floats8 vinv, vlen, vinv_len, vrx, vry;
    Ints8 key;
    std::memcpy(&key, keys + u, sizeof key);
    const Ints8 m = key & material_mask, inv_bits = key & ~material_mask;
    std::memcpy(&vinv, &inv_bits, sizeof vinv);
    std::memcpy(&vlen, len + u, sizeof vlen);
    std::memcpy(&vinv_len, inv_len + u, sizeof vinv_len);
    std::memcpy(&vrx, rx + u, sizeof vrx);
    std::memcpy(&vry, ry + u, sizeof vry);
    const Floats8 z = one / vinv;  // +inf for the sky
    const Floats8 range = z * vlen;
    const Floats8 zf = z < far_z ? z : far_z;
    // The ground's square under the point (floor of either coordinate, less one where the
    // truncation rounded up).
    const Floats8 px = ox + (dir_x + vrx) * zf, py = oy + (dir_y + vry) * zf;
    Ints8 fx = __builtin_convertvector(px, Ints8), fy = __builtin_convertvector(py, Ints8);
    fx += px < __builtin_convertvector(fx, Floats8);
    fy += py < __builtin_convertvector(fy, Floats8);
    const Ints8 square = (fx + fy) & 1;
    const Floats8 h = (oz + dir_z * zf - ground_z) * inv_height;
    const Floats8 h_above = h < zero ? zero : h;
    const Floats8 height = h_above > one ? one : h_above;
    // exp(-x), as (exp(-x / 64))^64 with a cubic for the inner exponential (0 beyond x = 16).
    const Floats8 x = range * inv_fog;
    const Floats8 y = (x < fog_cap ? x : fog_cap) * (1.0f / 64);
    Floats8 keep = one - y * (one - y * (half - y * (1.0f / 6)));
    for (int k = 0; k < 6; ++k) keep *= keep;
    const Ints8 sky = (m == sky_m) | ((range > max_range) & (m != target_m));
    const Ints8 ground = (m == ground_m) | (m == ground_face_m);
    const Ints8 entry = ground ? square : ((m - 2) & 7);
    const Floats8 elevation_raw = dir_z * vinv_len;
    const Floats8 elevation = elevation_raw > zero ? elevation_raw : zero;
    // Sky: the horizon's level plus the zenith's rise x the elevation; else the horizon's level
    // plus keep x the lit colour's difference to it.
    const Floats8 rise = sky ? elevation : keep * height, scale = sky ? zero : keep;
    for (int k = 0; k < 3; ++k) {
      Floats8 lit_low, lit_rise;
      lookup(low_table[k], entry, lit_low);
      lookup(rise_table[k], entry, lit_rise);
      const Floats8 slope = sky ? zenith[k] : lit_rise;
      const Floats8 colour = horizon[k] + lit_low * scale + slope * rise;
      const Ints8 levels = __builtin_convertvector(colour, Ints8);
      std::memcpy(levels_row[k] + u, &levels, sizeof levels);
    }
    if (!depth) continue;
    const Floats8 shown_depth = sky ? inf : range;
    std::memcpy(depth + u, &shown_depth, sizeof shown_depth);
    const Ints8 solid = m == target_m ? kind_target : kind_obstacle;
    const Ints8 lit = ground ? kind_ground : solid;
    const Ints8 kinds = sky ? kind_sky : lit;
    std::memcpy(scratch.kind.data() + u, &kinds, sizeof kinds);
  }
  for (int k = 0; k < 3; ++k) {
    const std::int32_t* levels = scratch.colour[k].data();
    std::uint8_t* const channel = out[k];  // (a byte stored through out[k] could alias out)
    for (int u = 0; u < W; ++u) channel[u] = static_cast<std::uint8_t>(levels[u]);
  }
  if (!kind) return;
  const std::int32_t* kinds = scratch.kind.data();
  for (int u = 0; u < W; ++u) kind[u] = static_cast<std::uint8_t>(kinds[u]);
}

// The target's capsule (radius r around segment a-b) seen from the camera's centre o: what
// capsuleRow needs, set once per frame. The rays are o + z d with d = f + X r + Y u, whose forward
// component is 1: z is the forward depth.
struct CapsuleView {
  double oa[3], ob[3], ab[3], a[3], o[3], sun[3];
  double r2, L2, aoab, side_c;
  bool segment;  // a and b apart (else a sphere)

  CapsuleView(const TPoint3D& origin, const TPoint3D& pa, const TPoint3D& pb, double radius) {
    const TPoint3D& s = sunDirection();
    for (int k = 0; k < 3; ++k) {
      oa[k] = origin[k] - pa[k];
      ob[k] = origin[k] - pb[k];
      ab[k] = pb[k] - pa[k];
      a[k] = pa[k];
      o[k] = origin[k];
      sun[k] = s[k];
    }
    r2 = radius * radius;
    L2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
    aoab = oa[0] * ab[0] + oa[1] * ab[1] + oa[2] * ab[2];
    side_c = L2 * (oa[0] * oa[0] + oa[1] * oa[1] + oa[2] * oa[2]) - aoab * aoab - r2 * L2;
    segment = L2 > 1e-12;
  }
};

// Over columns [u0, u1) of a row whose rays are d = base + X[u] right (right has no z): the
// forward depth z[u] at which each first meets the capsule (inf: never), its range along the
// ray, and the light of the capsule's surface there (sunLight of its normal). The same tests as
// rayCapsule (the two end spheres, then the side between them), written without branches in a
// loop the compiler vectorises.
CINECHASER_VECTOR_CLONES void capsuleRow(const CapsuleView& cv, const double base[3],
                                         const double right[2], const double* X, int u0, int u1,
                                         double* z, double* range, double* light) {
  const CapsuleView c = cv;  // by value: no store below may alias it
  const double bx = base[0], by = base[1], dz = base[2], rx = right[0], ry = right[1];
  const double ca = c.oa[0] * c.oa[0] + c.oa[1] * c.oa[1] + c.oa[2] * c.oa[2] - c.r2,
               cb = c.ob[0] * c.ob[0] + c.ob[1] * c.ob[1] + c.ob[2] * c.ob[2] - c.r2;
  const bool segment = c.segment;
  const double inv_L2 = segment ? 1 / c.L2 : 0;  // a sphere: its centre is the nearest point
  for (int u = u0; u < u1; ++u) {
    const double dx = bx + rx * X[u], dy = by + ry * X[u];
    const double dd = dx * dx + dy * dy + dz * dz;
    // The first root t >= 0 of dd t^2 + 2 B t + C (a sphere's), inf when none.
    const auto sphere = [&](const double* oc, double C) {
      const double B = dx * oc[0] + dy * oc[1] + dz * oc[2], disc = B * B - dd * C;
      const double s = std::sqrt(disc > 0 ? disc : 0);
      const double t_near = (-B - s) / dd, t_far = (-B + s) / dd;
      const double t = t_near >= 0 ? t_near : t_far;
      return (disc >= 0) & (t >= 0) ? t : kInf;
    };
    const double ta = sphere(c.oa, ca), tb = sphere(c.ob, cb);
    // The side: |(oa + t d) x ab|^2 = r^2 |ab|^2 with the foot inside the segment.
    const double dab = dx * c.ab[0] + dy * c.ab[1] + dz * c.ab[2];
    const double A = c.L2 * dd - dab * dab,
                 B = c.L2 * (dx * c.oa[0] + dy * c.oa[1] + dz * c.oa[2]) - c.aoab * dab;
    const double disc = B * B - A * c.side_c;
    const double s = std::sqrt(disc > 0 ? disc : 0);
    const double t1 = (-B - s) / A, t2 = (-B + s) / A;
    const double f1 = c.aoab + t1 * dab, f2 = c.aoab + t2 * dab;
    const bool side = segment & (A > 1e-12 * dd) & (disc >= 0);
    const bool ok1 = side & (t1 >= 0) & (f1 >= 0) & (f1 <= c.L2),
               ok2 = side & (t2 >= 0) & (f2 >= 0) & (f2 <= c.L2);
    const double ts = ok1 ? t1 : (ok2 ? t2 : kInf);
    const double tab = ta < tb ? ta : tb;
    const double t = tab < ts ? tab : ts;
    z[u] = t;
    range[u] = t * std::sqrt(dd);
    // The normal at p = o + t d: from the nearest point of the segment to p.
    const double px = c.o[0] + t * dx, py = c.o[1] + t * dy, pz = c.o[2] + t * dz;
    const double along =
        ((px - c.a[0]) * c.ab[0] + (py - c.a[1]) * c.ab[1] + (pz - c.a[2]) * c.ab[2]) * inv_L2;
    const double above = along < 0 ? 0 : along;
    const double q = above > 1 ? 1 : above;
    const double nx = px - (c.a[0] + c.ab[0] * q), ny = py - (c.a[1] + c.ab[1] * q),
                 nz = pz - (c.a[2] + c.ab[2] * q);
    const double n = std::sqrt(nx * nx + ny * ny + nz * nz);
    const double cosine = n > 0 ? (nx * c.sun[0] + ny * c.sun[1] + nz * c.sun[2]) / n : c.sun[2];
    light[u] = kAmbient + kDiffuse * (cosine > 0 ? cosine : 0);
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

  // Rows of the depth keys are `stride` long, whole groups of eight (depthTestSpan's).
  const int stride = (W + kLanes - 1) / kLanes * kLanes;
  std::vector<double> X(W), Y(H);
  std::vector<float> Xf(stride);
  for (int u = 0; u < W; ++u) {
    X[u] = columnX(ax, W, u);
    Xf[u] = static_cast<float>(X[u]);
  }
  std::fill(Xf.begin() + W, Xf.end(), Xf[W - 1]);  // columns past the image, never drawn
  for (int v = 0; v < H; ++v) Y[v] = rowY(ax, H, v);
  const Palette pal = palette(opt.colours);
  const bool planar = opt.colours == FrameColours::kYCbCrPlanes;
  // The target's colour in the frame's colours: offset + linear x its light.
  const cv::Vec3d target_offset = planar ? toYCbCr({0, 0, 0}) : cv::Vec3d(0, 0, 0),
                  target_linear = planar ? yccLinear(kTargetColour) : kTargetColour;
  const FloatAxes fax(ax);
  std::vector<float> rx(W), ry(W);
  for (int u = 0; u < W; ++u) {
    rx[u] = static_cast<float>(ax.r.x * X[u]);
    ry[u] = static_cast<float>(ax.r.y * X[u]);
  }
  const auto ox = static_cast<float>(o.x), oy = static_cast<float>(o.y),
             oz = static_cast<float>(o.z), ground_z = static_cast<float>(world.ground_z),
             max_range = static_cast<float>(opt.max_range),
             inv_height = static_cast<float>(1 / std::max(1.0, top_z - world.ground_z)),
             inv_fog_distance = static_cast<float>(1 / opt.fog_distance);
  const RayLengths& lens = rayLengths(ax, W, H);
  // The depth key (depthKey) per pixel, every entry written below; kept per thread. (The band
  // threads use it through a reference: a thread_local named there is their own.)
  thread_local std::vector<std::int32_t> key_buffer;
  std::vector<std::int32_t>& keys = key_buffer;
  keys.resize(static_cast<std::size_t>(stride) * H);
  // Whether anything but sky may have been drawn on a row (if not, its keys are all 0).
  thread_local std::vector<std::uint8_t> row_drawn_buffer;
  std::vector<std::uint8_t>& row_drawn = row_drawn_buffer;
  row_drawn.resize(H);
  // ceil(x) for x >= 0 (truncation is the floor there).
  const auto ceilNonNegative = [](double x) {
    const int i = static_cast<int>(x);
    return i + (i < x);
  };

  const auto rows = [&](int v_begin, int v_end) {
    // The ground plane, seen when the camera is above it and the ray descends.
    for (int v = v_begin; v < v_end; ++v) {
      const double dz = ax.f.z + Y[v] * ax.u.z;  // the ray's rise (r has no z)
      const double inv = o.z > world.ground_z && dz < 0 ? dz / (world.ground_z - o.z) : 0;
      fillKeys(&keys[static_cast<std::size_t>(v) * stride], stride,
               inv > 0 ? depthKey(static_cast<float>(inv), kGround) : 0);
      row_drawn[v] = inv > 0;
    }
    // The faces, nearest wins (a larger inverse depth). A row's span lies between the crossings
    // of the edges that cover it (half-open in y), each edge visited over its own rows only.
    thread_local std::vector<double> span_left, span_right;
    span_left.resize(H);
    span_right.resize(H);
    const auto inBand = [&](double y) { return std::clamp(y, 1.0 * v_begin, 1.0 * v_end); };
    for (const ScreenPolygon& sp : polygons) {
      const int r0 = ceilNonNegative(inBand(sp.y_min)), r1 = ceilNonNegative(inBand(sp.y_max));
      if (r0 >= r1) continue;
      std::fill(span_left.begin() + r0, span_left.begin() + r1, kInf);
      std::fill(span_right.begin() + r0, span_right.begin() + r1, -kInf);
      for (int k = 0; k < sp.n; ++k) {
        const int k1 = k + 1 == sp.n ? 0 : k + 1;
        const double y0 = sp.y[k], y1 = sp.y[k1];
        // Rows v with y0 <= v < y1 or y1 <= v < y0.
        const int e0 = ceilNonNegative(inBand(std::min(y0, y1)));
        const int e1 = ceilNonNegative(inBand(std::max(y0, y1)));
        if (e0 >= e1) continue;
        const double slope = (sp.x[k1] - sp.x[k]) / (y1 - y0);
        for (int v = e0; v < e1; ++v) {
          const double x = sp.x[k] + (v - y0) * slope;
          span_left[v] = std::min(span_left[v], x);
          span_right[v] = std::max(span_right[v], x);
        }
      }
      const auto a = static_cast<float>(sp.a);
      for (int v = r0; v < r1; ++v) {
        const double xl = span_left[v], xr = span_right[v];
        if (!(xl < xr)) continue;
        // Columns whose centres lie in [xl, xr).
        const int c0 = ceilNonNegative(std::clamp(xl, 0.0, static_cast<double>(W)));
        const int c1 = ceilNonNegative(std::clamp(xr, 0.0, static_cast<double>(W)));
        if (c0 >= c1) continue;
        const auto row = static_cast<float>(sp.b * Y[v] + sp.c);
        depthTestSpan(a, row, Xf.data(), c0, c1, sp.material,
                      &keys[static_cast<std::size_t>(v) * stride]);
        row_drawn[v] = 1;
      }
    }
    // The target's capsule, where nothing nearer hides it; the light of its pixels kept for the
    // shading (by pixel of the target's box).
    thread_local std::vector<double> capsule_z, capsule_range, capsule_light;
    thread_local std::vector<float> target_light;
    const int box_w = target_box.width;
    capsule_z.resize(W);
    capsule_range.resize(W);
    capsule_light.resize(W);
    target_light.resize(static_cast<std::size_t>(box_w) * target_box.height);
    const CapsuleView capsule(o, sample.target, sample.aim, opt.target_radius);
    const double right[2] = {ax.r.x, ax.r.y};
    for (int v = std::max(v_begin, target_box.y); v < std::min(v_end, target_box.br().y); ++v) {
      const double base[3] = {ax.f.x + ax.u.x * Y[v], ax.f.y + ax.u.y * Y[v],
                              ax.f.z + ax.u.z * Y[v]};
      capsuleRow(capsule, base, right, X.data(), target_box.x, target_box.br().x, capsule_z.data(),
                 capsule_range.data(), capsule_light.data());
      for (int u = target_box.x; u < target_box.br().x; ++u) {
        const std::size_t idx = static_cast<std::size_t>(v) * stride + u;
        // Nearer than what the buffer holds: z < 1 / inverse depth (the sky's is 0).
        if (capsule_range[u] <= opt.max_range && capsule_z[u] * keyInverseDepth(keys[idx]) < 1) {
          keys[idx] = depthKey(static_cast<float>(1 / capsule_z[u]), kTarget);
          row_drawn[v] = 1;
          target_light[static_cast<std::size_t>(v - target_box.y) * box_w + u - target_box.x] =
              static_cast<float>(capsule_light[u]);
        }
      }
    }
    // Shading, once per pixel: planar channels row by row, into the image's planes, or
    // interleaved into the BGR image per band.
    thread_local RowScratch scratch;
    thread_local std::array<std::vector<std::uint8_t>, 3> planes;
    const int band_rows = v_end - v_begin;
    if (!planar)
      for (auto& plane : planes) plane.resize(static_cast<std::size_t>(W) * band_rows);
    for (int v = v_begin; v < v_end; ++v) {
      const auto fy = static_cast<float>(Y[v]);
      const RowGeometry geometry{ox,
                                 oy,
                                 oz,
                                 ground_z,
                                 fax.f[0] + fax.u[0] * fy,
                                 fax.f[1] + fax.u[1] * fy,
                                 fax.f[2] + fax.u[2] * fy,  // r has no z
                                 max_range,
                                 inv_height,
                                 inv_fog_distance};
      const std::size_t row = static_cast<std::size_t>(v) * stride,
                        lens_row = static_cast<std::size_t>(v) * W,
                        plane_row = static_cast<std::size_t>(v - v_begin) * W;
      std::uint8_t* const out[3] = {
          planar ? fr.image.ptr<std::uint8_t>(v) : &planes[0][plane_row],
          planar ? fr.image.ptr<std::uint8_t>(H + v) : &planes[1][plane_row],
          planar ? fr.image.ptr<std::uint8_t>(2 * H + v) : &planes[2][plane_row]};
      shadeRow(geometry, pal, W, &keys[row], !row_drawn[v], &lens.len[lens_row],
               &lens.inv_len[lens_row], rx.data(), ry.data(), scratch, out,
               opt.depth_and_kind ? fr.depth.ptr<float>(v) : nullptr,
               opt.depth_and_kind ? fr.kind.ptr<std::uint8_t>(v) : nullptr);
      if (v < target_box.y || v >= target_box.br().y) continue;
      // The target's pixels: lit by the capsule's normal, not faded with depth.
      const float* lights = &target_light[static_cast<std::size_t>(v - target_box.y) * box_w];
      for (int u = target_box.x; u < target_box.br().x; ++u) {
        if (keyMaterial(keys[row + u]) != kTarget) continue;
        const cv::Vec3b c =
            toPixel(target_offset + target_linear * static_cast<double>(lights[u - target_box.x]));
        for (int k = 0; k < 3; ++k) out[k][u] = c[k];
      }
    }
    if (band_rows > 0 && !planar) {
      const cv::Mat channels[3] = {cv::Mat(band_rows, W, CV_8U, planes[0].data()),
                                   cv::Mat(band_rows, W, CV_8U, planes[1].data()),
                                   cv::Mat(band_rows, W, CV_8U, planes[2].data())};
      cv::Mat band = fr.image.rowRange(v_begin, v_end);
      cv::merge(channels, 3, band);
    }
  };
  forRowBands(H, opt.threads, rows);
}

}  // namespace cinechaser
