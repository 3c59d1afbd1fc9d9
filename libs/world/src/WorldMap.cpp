#include "OctreeLoader.h"

#include <cinechaser/core/Options.h>
#include <cinechaser/io/TextFormat.h>
#include <cinechaser/world/WorldMap.h>
#include <mrpt/config/CConfigFileMemory.h>
#include <mrpt/io/CFileGZInputStream.h>
#include <mrpt/io/CMemoryStream.h>
#include <mrpt/maps/COccupancyGridMap2D.h>
#include <mrpt/maps/COctoMap.h>
#include <mrpt/maps/CSimpleMap.h>
#include <mrpt/maps/CSimplePointsMap.h>
#include <mrpt/serialization/CArchive.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace cinechaser {

struct WorldMap::Impl {
  Source source = Source::kPrimitives;
  std::string description;
  mrpt::math::TBoundingBox bounds;
  double native_resolution = 0;
  std::unique_ptr<octomap::OcTree> tree;     // kOctoMap
  std::vector<mrpt::math::TPoint3D> points;  // kPointCloud
  bool extruded = false;      // kGridMap2D, or kPointCloud whose points become walls over [z0, z1]
  PrimitiveWorld primitives;  // kPrimitives
  // kGridMap2D: cells of a 2D grid (i + nx * j) from (x0, y0), extruded over [z0, z1].
  double x0 = 0, y0 = 0, res2d = 0, z0 = 0, z1 = 0;
  int nx2d = 0, ny2d = 0;
  std::vector<OccupancyGrid::Cell> cells2d;
};

namespace {

namespace fs = std::filesystem;

// Tolerance (in cells) for deciding that a leaf face or a region corner lies on a voxel face.
constexpr double kFaceTol = 1e-6;

void requireFile(const std::string& kind, const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw MapLoadError(kind + " '" + path + "': file does not exist");
  if (!fs::is_regular_file(path, ec))
    throw MapLoadError(kind + " '" + path + "': not a regular file");
}

/// [lo, hi] clamped to the cells [0, n - 1] in floating point (far or huge leaves and boxes
/// must not overflow an int); false when empty.
bool clampedRange(double a, double b, int n, int& lo, int& hi) {
  if (!(a <= b) || b < 0 || a > n - 1) return false;
  lo = static_cast<int>(std::max(0.0, a));
  hi = static_cast<int>(std::min(static_cast<double>(n - 1), b));
  return lo <= hi;
}

/// Cell index range [lo, hi] of the cells whose interior overlaps [a, b] on one axis.
bool overlapRange(double a, double b, double min, double res, int n, int& lo, int& hi) {
  return clampedRange(std::floor((a - min) / res + kFaceTol),
                      std::ceil((b - min) / res - kFaceTol) - 1, n, lo, hi);
}

/// Cell index range [lo, hi] of the cells whose centre lies in [a, b] on one axis.
bool centreRange(double a, double b, double min, double res, int n, int& lo, int& hi) {
  return clampedRange(std::ceil((a - min) / res - 0.5), std::floor((b - min) / res - 0.5), n, lo,
                      hi);
}

/// Index box [lo, hi] (per axis) of the cells whose centre lies in `box`; false if none.
bool centreBox(const GridGeometry& g, const mrpt::math::TBoundingBox& box, int lo[3], int hi[3]) {
  return centreRange(box.min.x, box.max.x, g.min.x, g.resolution, g.nx, lo[0], hi[0]) &&
         centreRange(box.min.y, box.max.y, g.min.y, g.resolution, g.ny, lo[1], hi[1]) &&
         centreRange(box.min.z, box.max.z, g.min.z, g.resolution, g.nz, lo[2], hi[2]);
}

/// Sets every cell whose centre lies in `box` to `value`.
void fillCentresIn(OccupancyGrid& grid, const mrpt::math::TBoundingBox& box,
                   OccupancyGrid::Cell value) {
  int lo[3], hi[3];
  if (!centreBox(grid.geometry(), box, lo, hi)) return;
  for (int k = lo[2]; k <= hi[2]; ++k)
    for (int j = lo[1]; j <= hi[1]; ++j)
      for (int i = lo[0]; i <= hi[0]; ++i) grid.setCell(i, j, k, value);
}

void rasterizeOcTree(const octomap::OcTree& tree, OccupancyGrid& grid) {
  const auto& g = grid.geometry();
  const double res = tree.getResolution();
  const int depth = static_cast<int>(tree.getTreeDepth());
  const double centre_key = static_cast<double>(1u << (depth - 1));  // key of coordinate 0
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    // Leaf cube from its integer key (exact), not from octomap's float coordinates.
    const octomap::OcTreeKey key = it.getIndexKey();
    const double size = res * static_cast<double>(1u << (depth - static_cast<int>(it.getDepth())));
    const double x0 = (key[0] - centre_key) * res, y0 = (key[1] - centre_key) * res,
                 z0 = (key[2] - centre_key) * res;
    int i0, i1, j0, j1, k0, k1;
    if (!overlapRange(x0, x0 + size, g.min.x, g.resolution, g.nx, i0, i1) ||
        !overlapRange(y0, y0 + size, g.min.y, g.resolution, g.ny, j0, j1) ||
        !overlapRange(z0, z0 + size, g.min.z, g.resolution, g.nz, k0, k1))
      continue;
    const bool occupied = tree.isNodeOccupied(*it);
    for (int k = k0; k <= k1; ++k)
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i) {
          const std::size_t idx = g.index(i, j, k);
          if (occupied)
            grid.setCellAtIndex(idx, OccupancyGrid::kOccupied);
          else if (grid.cellAtIndex(idx) == OccupancyGrid::kUnknown)
            grid.setCellAtIndex(idx, OccupancyGrid::kFree);
        }
  }
}

void rasterizeGridMap2D(const WorldMap::Impl& m, OccupancyGrid& grid) {
  const auto& g = grid.geometry();
  int k0, k1;
  if (!centreRange(m.z0, m.z1, g.min.z, g.resolution, g.nz, k0, k1)) return;
  for (int j2 = 0; j2 < m.ny2d; ++j2)
    for (int i2 = 0; i2 < m.nx2d; ++i2) {
      const auto c =
          m.cells2d[static_cast<std::size_t>(i2) + static_cast<std::size_t>(m.nx2d) * j2];
      if (c == OccupancyGrid::kUnknown) continue;
      const double x = m.x0 + i2 * m.res2d, y = m.y0 + j2 * m.res2d;
      int i0, i1, j0, j1;
      if (!overlapRange(x, x + m.res2d, g.min.x, g.resolution, g.nx, i0, i1) ||
          !overlapRange(y, y + m.res2d, g.min.y, g.resolution, g.ny, j0, j1))
        continue;
      for (int k = k0; k <= k1; ++k)
        for (int j = j0; j <= j1; ++j)
          for (int i = i0; i <= i1; ++i) {
            const std::size_t idx = g.index(i, j, k);
            if (c == OccupancyGrid::kOccupied)
              grid.setCellAtIndex(idx, OccupancyGrid::kOccupied);
            else if (grid.cellAtIndex(idx) == OccupancyGrid::kUnknown)
              grid.setCellAtIndex(idx, OccupancyGrid::kFree);
          }
    }
}

void rasterizePrimitives(const PrimitiveWorld& world, OccupancyGrid& grid) {
  const auto& g = grid.geometry();
  for (const auto& p : world.primitives()) {
    int lo[3], hi[3];
    if (!centreBox(g, p.boundingBox(), lo, hi)) continue;
    for (int k = lo[2]; k <= hi[2]; ++k)
      for (int j = lo[1]; j <= hi[1]; ++j)
        for (int i = lo[0]; i <= hi[0]; ++i)
          if (p.contains(g.cellCenter(i, j, k))) grid.setCell(i, j, k, OccupancyGrid::kOccupied);
  }
}

void rasterizePoints(const WorldMap::Impl& m, OccupancyGrid& grid) {
  const auto& g = grid.geometry();
  if (!m.extruded) {
    for (const auto& p : m.points) {
      const auto c = g.cellOf(p);
      if (g.validCell(c[0], c[1], c[2])) grid.setCell(c[0], c[1], c[2], OccupancyGrid::kOccupied);
    }
    return;
  }
  int k0, k1;  // the walls' heights
  if (!centreRange(m.z0, m.z1, g.min.z, g.resolution, g.nz, k0, k1)) return;
  for (const auto& p : m.points) {
    const auto c = g.cellOf({p.x, p.y, g.min.z});
    if (!g.validCell(c[0], c[1], 0)) continue;
    for (int k = k0; k <= k1; ++k) grid.setCell(c[0], c[1], k, OccupancyGrid::kOccupied);
  }
}

std::string withFile(const std::string& ini_path, const ConfigError& e) {
  return ini_path + ": " + e.what();
}

}  // namespace

// ---------------------------------------------------------------- loaders

namespace {

/// Reads one MRPT object from a (possibly gzipped) file; MapLoadError names the file and the
/// deserialiser's complaint (cut to 300 characters).
template <typename T>
void readSerialized(const std::string& path, const std::string& kind, const std::string& type,
                    T& object) {
  try {
    mrpt::io::CFileGZInputStream in(path);
    if (!in.fileOpenCorrectly())
      throw MapLoadError(kind + " '" + path + "': cannot be opened for reading");
    auto archive = mrpt::serialization::archiveFrom(in);
    archive >> object;
  } catch (const MapLoadError&) {
    throw;
  } catch (const std::exception& e) {
    std::string what = e.what();
    if (what.size() > 300) what = what.substr(0, 300) + "...";
    throw MapLoadError(kind + " '" + path + "': not a readable " + type + " (" + what + ")");
  }
}

WorldMap::Impl octoMapImpl(std::unique_ptr<octomap::OcTree> tree, const std::string& name) {
  WorldMap::Impl impl;
  impl.source = WorldMap::Source::kOctoMap;
  impl.tree = std::move(tree);
  impl.native_resolution = impl.tree->getResolution();
  double x0, y0, z0, x1, y1, z1;
  impl.tree->getMetricMin(x0, y0, z0);
  impl.tree->getMetricMax(x1, y1, z1);
  impl.bounds = {{x0, y0, z0}, {x1, y1, z1}};
  std::ostringstream os;
  os << name << " (OcTree, " << impl.native_resolution << " m leaves, " << impl.tree->size()
     << " nodes)";
  impl.description = os.str();
  return impl;
}

}  // namespace

WorldMap WorldMap::loadOctoMap(const std::string& bt_path) {
  return WorldMap(
      std::make_shared<Impl>(octoMapImpl(readOcTreeFile(bt_path), "octomap '" + bt_path + "'")));
}

WorldMap WorldMap::fromOctoMap(const mrpt::maps::COctoMap& octo, const std::string& description) {
  if (octo.size() == 0) throw MapLoadError(description + ": holds an empty tree");
  // MRPT's installed headers do not expose the tree of a COctoMap; its serialization (class
  // version 3) ends with the tree as the bytes of a .bt file (octomap's writeBinary), a
  // length-prefixed string. Those bytes go through the checked reader, as a file would.
  mrpt::io::CMemoryStream buffer;
  auto archive = mrpt::serialization::archiveFrom(buffer);
  archive << octo;
  const std::string all(static_cast<const char*>(buffer.getRawBufferData()),
                        static_cast<std::size_t>(buffer.getTotalBytesCount()));
  const std::size_t start = all.find(kOctoMapBinaryHeader);
  std::uint32_t length = 0;
  if (start != std::string::npos && start >= sizeof(length))
    std::memcpy(&length, all.data() + start - sizeof(length), sizeof(length));  // little endian
  if (start == std::string::npos || start < sizeof(length) || start + length > all.size() ||
      all.size() - (start + length) > 1)
    throw MapLoadError(description +
                       ": the serialized mrpt::maps::COctoMap does not end with its binary tree "
                       "(an MRPT version with another COctoMap format?)");
  return WorldMap(std::make_shared<Impl>(
      octoMapImpl(readOcTreeBytes(all.substr(start, length), description), description)));
}

namespace {

/// Numbers on the first line of a points file that holds any: 2 for an "x y" file.
std::size_t columnsOfFirstLine(std::istream& in) {
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::size_t n = 0;
    for (std::string word; fields >> word;) ++n;
    if (n > 0) return n;
  }
  return 0;
}

}  // namespace

WorldMap WorldMap::loadPointCloud(const std::string& xyz_path, const PointExtrusion& extrusion) {
  requireFile("points file", xyz_path);
  std::ifstream f(xyz_path);
  if (!f) throw MapLoadError("points file '" + xyz_path + "': cannot be opened for reading");
  const bool planar = columnsOfFirstLine(f) == 2;  // "x y": a 2D point map, z = 0
  f.clear();
  f.seekg(0);
  mrpt::maps::CSimplePointsMap points;
  std::string error;
  if (!(planar ? points.load2D_from_text_stream(f, error)
               : points.load3D_from_text_stream(f, error)))
    throw MapLoadError("points file '" + xyz_path + "': " + error);
  if (points.empty()) throw MapLoadError("points file '" + xyz_path + "': holds no points");
  return fromPointCloud(points, "points '" + xyz_path + "'", extrusion);
}

WorldMap WorldMap::fromPointCloud(const mrpt::maps::CPointsMap& points,
                                  const std::string& description, const PointExtrusion& extrusion) {
  auto impl = std::make_shared<Impl>();
  impl->source = Source::kPointCloud;
  impl->points.reserve(points.size());
  auto bb = mrpt::math::TBoundingBox::PlusMinusInfinity();
  std::size_t skipped = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    double x, y, z;
    points.getPoint(i, x, y, z);
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
      ++skipped;
      continue;
    }
    impl->points.push_back({x, y, z});
    bb.updateWithPoint({x, y, z});
  }
  if (impl->points.empty())
    throw MapLoadError(description + ": holds no finite points (" + std::to_string(points.size()) +
                       " in total)");
  using Extrude = MapSourceOptions::Extrude;
  const double thickness = bb.max.z - bb.min.z;
  impl->extruded = extrusion.mode == Extrude::kAlways ||
                   (extrusion.mode == Extrude::kAuto && thickness <= kFlatMapThickness);
  std::ostringstream os;
  os << description << " (" << impl->points.size() << " points";
  if (skipped > 0) os << ", " << skipped << " non-finite points skipped";
  if (impl->extruded) {
    if (!(std::isfinite(extrusion.ground_z) && std::isfinite(extrusion.wall_height) &&
          extrusion.wall_height > 0))
      throw std::invalid_argument(
          "WorldMap::fromPointCloud: wall height " + std::to_string(extrusion.wall_height) +
          " from z = " + std::to_string(extrusion.ground_z) + " must be finite and > 0");
    impl->z0 = extrusion.ground_z;
    impl->z1 = extrusion.ground_z + extrusion.wall_height;
    os << "; note: a 2D map (its points lie within " << textformat::formatFixed(thickness, 2)
       << " m in z, at z = " << textformat::formatFixed(bb.min.z, 2)
       << "), extruded to walls from z = " << impl->z0 << " to " << impl->z1
       << " m ([world] extrude, ground_z, wall_height)";
    bb.min.z = impl->z0;
    bb.max.z = impl->z1;
  }
  os << ")";
  impl->bounds = bb;
  impl->description = os.str();
  return WorldMap(std::move(impl));
}

WorldMap WorldMap::loadSimpleMap(const std::string& path, const PointExtrusion& extrusion) {
  requireFile("simplemap", path);
  mrpt::maps::CSimpleMap simplemap;
  readSerialized(path, "simplemap", "MRPT simplemap", simplemap);
  if (simplemap.empty()) throw MapLoadError("simplemap '" + path + "': holds no observations");
  return fromSimpleMap(simplemap, "simplemap '" + path + "'", extrusion);
}

WorldMap WorldMap::fromSimpleMap(const mrpt::maps::CSimpleMap& simplemap,
                                 const std::string& description, const PointExtrusion& extrusion) {
  mrpt::maps::CSimplePointsMap points;
  points.loadFromSimpleMap(simplemap);
  std::ostringstream os;
  os << description << ", " << simplemap.size() << " frames";
  return fromPointCloud(points, os.str(), extrusion);
}

WorldMap WorldMap::loadGridMap(const std::string& path, double ground_z, double wall_height,
                               double image_resolution) {
  requireFile("gridmap", path);
  mrpt::maps::COccupancyGridMap2D grid;
  const auto ends = [&](const std::string& tail) {
    return path.size() >= tail.size() &&
           path.compare(path.size() - tail.size(), tail.size(), tail) == 0;
  };
  if (ends(".gridmap") || ends(".gridmap.gz")) {
    readSerialized(path, "gridmap", "COccupancyGridMap2D", grid);
  } else {
    if (!(image_resolution > 0))
      throw MapLoadError("gridmap image '" + path +
                         "': [world] image_resolution (metres per pixel) is required for an image");
    if (!grid.loadFromBitmapFile(path, static_cast<float>(image_resolution)))
      throw MapLoadError("gridmap image '" + path + "': not a readable image");
  }
  if (grid.getSizeX() == 0 || grid.getSizeY() == 0)
    throw MapLoadError("gridmap '" + path + "': holds no cells");
  return fromGridMap(grid, ground_z, wall_height, "gridmap '" + path + "'");
}

WorldMap WorldMap::fromGridMap(const mrpt::maps::COccupancyGridMap2D& grid, double ground_z,
                               double wall_height, const std::string& description) {
  if (!(std::isfinite(ground_z) && std::isfinite(wall_height) && wall_height > 0))
    throw std::invalid_argument(
        "WorldMap::fromGridMap: wall height " + std::to_string(wall_height) +
        " from z = " + std::to_string(ground_z) + " must be finite and > 0");
  constexpr float kOccupiedBelow = 0.45f, kFreeAbove = 0.55f;  // free probability of a cell
  auto impl = std::make_shared<Impl>();
  impl->source = Source::kGridMap2D;
  impl->extruded = true;
  impl->x0 = grid.getXMin();
  impl->y0 = grid.getYMin();
  impl->res2d = grid.getResolution();
  impl->nx2d = static_cast<int>(grid.getSizeX());
  impl->ny2d = static_cast<int>(grid.getSizeY());
  impl->z0 = ground_z;
  impl->z1 = ground_z + wall_height;
  impl->cells2d.resize(static_cast<std::size_t>(impl->nx2d) * impl->ny2d);
  std::size_t walls = 0, free = 0;
  for (int j = 0; j < impl->ny2d; ++j)
    for (int i = 0; i < impl->nx2d; ++i) {
      const float p = grid.getCell(i, j);
      auto& c =
          impl->cells2d[static_cast<std::size_t>(i) + static_cast<std::size_t>(impl->nx2d) * j];
      c = p < kOccupiedBelow ? OccupancyGrid::kOccupied
          : p > kFreeAbove   ? OccupancyGrid::kFree
                             : OccupancyGrid::kUnknown;
      walls += c == OccupancyGrid::kOccupied;
      free += c == OccupancyGrid::kFree;
    }
  impl->bounds = {
      {impl->x0, impl->y0, impl->z0},
      {impl->x0 + impl->nx2d * impl->res2d, impl->y0 + impl->ny2d * impl->res2d, impl->z1}};
  std::ostringstream os;
  os << description << " (2D grid " << impl->nx2d << "x" << impl->ny2d << " at " << impl->res2d
     << " m, " << walls << " wall and " << free << " free cells; note: a 2D map, extruded to walls "
     << "from z = " << impl->z0 << " to " << impl->z1 << " m ([world] ground_z, wall_height))";
  impl->description = os.str();
  return WorldMap(std::move(impl));
}

WorldMap WorldMap::loadPrimitives(const std::string& ini_path) {
  return fromPrimitives(PrimitiveWorld::loadFromFile(ini_path), "primitives '" + ini_path + "'");
}

WorldMap WorldMap::fromPrimitives(const PrimitiveWorld& world, const std::string& description) {
  if (world.primitives().empty())
    throw std::invalid_argument("WorldMap::fromPrimitives: '" + description + "' has no primitive");
  auto impl = std::make_shared<Impl>();
  impl->source = Source::kPrimitives;
  impl->primitives = world;
  impl->bounds = world.bounds();
  std::ostringstream os;
  os << description << " (" << world.primitives().size() << " solids)";
  impl->description = os.str();
  return WorldMap(std::move(impl));
}

WorldMap WorldMap::load(const MapSourceOptions& options, const std::string& base_dir) {
  fs::path p(options.path);
  if (p.empty()) throw std::invalid_argument("WorldMap::load: empty map path");
  if (p.is_relative()) p = fs::path(base_dir.empty() ? "." : base_dir) / p;
  const std::string path = p.lexically_normal().string();
  switch (options.source) {
    case MapSourceOptions::Source::kOctoMap:
      return loadOctoMap(path);
    case MapSourceOptions::Source::kPoints:
      return loadPointCloud(path, {options.extrude, options.ground_z, options.wall_height});
    case MapSourceOptions::Source::kSimpleMap:
      return loadSimpleMap(path, {options.extrude, options.ground_z, options.wall_height});
    case MapSourceOptions::Source::kPrimitives:
      return loadPrimitives(path);
    case MapSourceOptions::Source::kGridMap:
      return loadGridMap(path, options.ground_z, options.wall_height, options.image_resolution);
  }
  throw std::logic_error("WorldMap::load: unhandled map source");
}

WorldMap WorldMap::fromConfig(const mrpt::config::CConfigFileBase& cfg, const std::string& section,
                              const std::string& base_dir) {
  if (!cfg.sectionExists(section))
    throw ConfigError("missing section [" + section + "] (keys: source, path)");
  MapSourceOptions options;
  loadOptionsStrict(options, cfg, section);
  return load(options, base_dir);
}

WorldMap WorldMap::loadFromConfigFile(const std::string& ini_path, const std::string& section) {
  mrpt::config::CConfigFileMemory cfg;
  std::map<std::string, std::string> dirs;
  loadLayeredIni(ini_path, cfg, &dirs);
  const auto dir = dirs.find(section + ".path");
  const std::string base =
      dir != dirs.end() ? dir->second : fs::path(ini_path).parent_path().string();
  try {
    return fromConfig(cfg, section, base);
  } catch (const ConfigError& e) {
    throw ConfigError(withFile(ini_path, e));
  }
}

RasterOptions loadRasterOptions(const std::string& ini_path, const std::string& section) {
  mrpt::config::CConfigFileMemory cfg;
  loadLayeredIni(ini_path, cfg);
  RasterOptions options = RasterOptions::defaultsFor(section);
  try {
    loadOptionsStrict(options, cfg, section);
  } catch (const ConfigError& e) {
    throw ConfigError(withFile(ini_path, e));
  }
  return options;
}

// ---------------------------------------------------------------- queries

WorldMap::Source WorldMap::source() const { return impl_->source; }
const std::string& WorldMap::description() const { return impl_->description; }
mrpt::math::TBoundingBox WorldMap::bounds() const { return impl_->bounds; }
bool WorldMap::extruded() const { return impl_->extruded; }
double WorldMap::nativeResolution() const { return impl_->native_resolution; }
const PrimitiveWorld& WorldMap::primitives() const { return impl_->primitives; }

bool WorldMap::contentBounds(mrpt::math::TBoundingBox& box, double z_lo, double z_hi) const {
  auto bb = mrpt::math::TBoundingBox::PlusMinusInfinity();
  bool any = false;
  const auto add = [&](const mrpt::math::TPoint3D& lo, const mrpt::math::TPoint3D& hi) {
    if (hi.z < z_lo || lo.z > z_hi) return;
    bb.updateWithPoint({lo.x, lo.y, std::max(lo.z, z_lo)});
    bb.updateWithPoint({hi.x, hi.y, std::min(hi.z, z_hi)});
    any = true;
  };
  switch (impl_->source) {
    case Source::kOctoMap: {
      const auto& tree = *impl_->tree;
      const double res = tree.getResolution();
      const int depth = static_cast<int>(tree.getTreeDepth());
      const double centre_key = static_cast<double>(1u << (depth - 1));
      for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
        if (!tree.isNodeOccupied(*it)) continue;
        const octomap::OcTreeKey key = it.getIndexKey();
        const double size =
            res * static_cast<double>(1u << (depth - static_cast<int>(it.getDepth())));
        const mrpt::math::TPoint3D lo{(key[0] - centre_key) * res, (key[1] - centre_key) * res,
                                      (key[2] - centre_key) * res};
        add(lo, {lo.x + size, lo.y + size, lo.z + size});
      }
      break;
    }
    case Source::kPointCloud:
      for (const auto& p : impl_->points)
        if (impl_->extruded)
          add({p.x, p.y, impl_->z0}, {p.x, p.y, impl_->z1});
        else
          add(p, p);
      break;
    case Source::kPrimitives:
      for (const auto& p : impl_->primitives.primitives()) {
        const auto b = p.boundingBox();
        add(b.min, b.max);
      }
      break;
    case Source::kGridMap2D: {
      const auto& m = *impl_;
      for (int j = 0; j < m.ny2d; ++j)
        for (int i = 0; i < m.nx2d; ++i)
          if (m.cells2d[static_cast<std::size_t>(i) + static_cast<std::size_t>(m.nx2d) * j] ==
              OccupancyGrid::kOccupied)
            add({m.x0 + i * m.res2d, m.y0 + j * m.res2d, m.z0},
                {m.x0 + (i + 1) * m.res2d, m.y0 + (j + 1) * m.res2d, m.z1});
      break;
    }
  }
  if (any) box = bb;
  return any;
}

GridGeometry WorldMap::gridGeometry(const RasterOptions& options,
                                    const FlightEnvelope* envelope) const {
  options.validate("raster options");
  const double r = options.resolution;
  mrpt::math::TPoint3D lo = impl_->bounds.min, hi = impl_->bounds.max;
  if (options.region == RasterOptions::Region::kBox) {
    lo = options.region_min;
    hi = options.region_max;
  }
  bool content_box = false;  // the region holds the content box (a cloud: points on its faces)
  if (options.region == RasterOptions::Region::kContent) {
    const double inf = std::numeric_limits<double>::infinity();
    const double z_lo = envelope ? envelope->box.min.z - options.content_margin : -inf;
    const double z_hi = envelope ? envelope->box.max.z + options.content_margin : inf;
    mrpt::math::TBoundingBox c;
    const bool has_content = contentBounds(c, z_lo, z_hi);
    if (has_content || envelope) {
      // The envelope counts within the map's bounds in x and y (outside them, no field is
      // needed: the map says nothing there), and over its whole altitude band in z.
      FlightEnvelope e;
      if (envelope) {
        const auto& m = impl_->bounds;
        e.box = envelope->box;
        e.box.min.x = std::clamp(e.box.min.x, m.min.x, m.max.x);
        e.box.max.x = std::clamp(e.box.max.x, m.min.x, m.max.x);
        e.box.min.y = std::clamp(e.box.min.y, m.min.y, m.max.y);
        e.box.max.y = std::clamp(e.box.max.y, m.min.y, m.max.y);
      }
      auto bb = has_content ? c : e.box;
      if (envelope) {
        bb = bb.unionWith(e.box);
        bb.min.z = std::max(bb.min.z, z_lo);
        bb.max.z = std::min(bb.max.z, z_hi);
      }
      lo = bb.min;
      hi = bb.max;
      content_box = has_content;
    }
  }
  auto snapDown = [r](double v) { return std::floor(v / r + kFaceTol) * r; };
  auto snapUp = [r](double v) { return std::ceil(v / r - kFaceTol) * r; };
  const mrpt::math::TPoint3D a{snapDown(lo.x), snapDown(lo.y), snapDown(lo.z)};
  // A point cloud's extreme points lie on its bounds: keep the cells that hold them.
  const bool keep_max = impl_->source == Source::kPointCloud &&
                        (options.region == RasterOptions::Region::kMap || content_box);
  auto upper = [&](double v, double lower) {
    return std::max(keep_max ? (std::floor(v / r) + 1) * r : snapUp(v), lower + r);
  };
  const mrpt::math::TPoint3D b{upper(hi.x, a.x), upper(hi.y, a.y), upper(hi.z, a.z)};
  try {
    return GridGeometry::covering(a, b, r, options.max_memory_gb * 1e9);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("rasterising " + impl_->description + ": " + e.what() +
                                "; raise max_memory_gb, use a coarser resolution or region = box");
  }
}

OccupancyGrid WorldMap::rasterize(const RasterOptions& options, FloorDetection* floor,
                                  const FlightEnvelope* envelope) const {
  const GridGeometry g = gridGeometry(options, envelope);
  const double r = g.resolution;
  OccupancyGrid grid(g, OccupancyGrid::kUnknown);
  switch (impl_->source) {
    case Source::kOctoMap:
      rasterizeOcTree(*impl_->tree, grid);
      break;
    case Source::kPointCloud:
      fillCentresIn(grid, impl_->bounds, OccupancyGrid::kFree);
      rasterizePoints(*impl_, grid);
      break;
    case Source::kPrimitives:
      fillCentresIn(grid, impl_->bounds, OccupancyGrid::kFree);
      rasterizePrimitives(impl_->primitives, grid);
      break;
    case Source::kGridMap2D:
      rasterizeGridMap2D(*impl_, grid);
      break;
  }
  // The floor is found in what the map says, before unknown space is turned into obstacles.
  FloorDetection found;
  if (options.floor_auto) {
    found = detectFloor(grid, options.floor_max_thickness);
    removeFloor(grid, found);
  }
  if (floor) *floor = found;
  if (options.unknown_is_occupied)
    for (std::size_t idx = 0; idx < g.size(); ++idx)
      if (grid.cellAtIndex(idx) == OccupancyGrid::kUnknown)
        grid.setCellAtIndex(idx, OccupancyGrid::kOccupied);
  mrpt::math::TBoundingBox content;
  if (options.unknown_auto && contentBounds(content)) {
    int lo[3], hi[3];
    if (centreBox(g, content, lo, hi))
      for (int k = lo[2]; k <= hi[2]; ++k)
        for (int j = lo[1]; j <= hi[1]; ++j)
          for (int i = lo[0]; i <= hi[0]; ++i)
            if (grid.cell(i, j, k) == OccupancyGrid::kUnknown)
              grid.setCell(i, j, k, OccupancyGrid::kOccupied);
  }
  // A voxel that reaches below the height is freed: its lower face, not its centre, is compared.
  const std::size_t layer = static_cast<std::size_t>(g.nx) * g.ny;
  for (int k = 0; k < g.nz && g.min.z + k * r < options.ignore_below_z - kFaceTol * r; ++k)
    for (std::size_t idx = k * layer; idx < (k + 1) * layer; ++idx)
      grid.setCellAtIndex(idx, OccupancyGrid::kFree);
  return grid;
}

}  // namespace cinechaser
