#pragma once
// A 3D world map from one of several sources, rasterised on demand into dense grids.
#include <cinechaser/world/FloorDetection.h>
#include <cinechaser/world/MapSourceOptions.h>
#include <cinechaser/world/OccupancyGrid.h>
#include <cinechaser/world/PrimitiveWorld.h>
#include <cinechaser/world/RasterOptions.h>
#include <mrpt/math/TBoundingBox.h>

#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

namespace mrpt::maps {
class COccupancyGridMap2D;
class COctoMap;
class CPointsMap;
class CSimpleMap;
}  // namespace mrpt::maps

namespace cinechaser {

/// A map file that is missing, unreadable, truncated or of the wrong kind; what() names the file.
class MapLoadError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The space a run flies in, which its fields must cover (built by the scenario from the target's
/// path, the chaser's start and reach, and the preplanner's altitude band).
struct FlightEnvelope {
  mrpt::math::TBoundingBox box;  ///< [m] xy: the target's path and the chaser's reach; z: the
                                 ///< altitude band (the target's and the viewpoints' heights)
};

/// How a points or simplemap source becomes 3D: a flat point map (a 2D map) is extruded into
/// walls over z in [ground_z, ground_z + wall_height] (MapSourceOptions' keys of the same names).
struct PointExtrusion {
  MapSourceOptions::Extrude mode = MapSourceOptions::Extrude::kNever;  ///< kNever: as read (3D)
  double ground_z = 0.0;                                               ///< [m] the walls' base
  double wall_height = 2.5;                                            ///< [m] the walls' height
};

/// An immutable world map (cheap to copy: copies share the data). Rasterisation rules:
/// - octomap: a voxel is occupied if an occupied leaf overlaps it, else free if a free
///   leaf overlaps it, else unknown (leaves larger than a voxel cover several voxels);
/// - points: the voxel holding a point is occupied; other voxels inside the cloud's
///   bounding box are free (a cloud carries no free-space information); extruded points: the
///   same for the column of voxels over each point whose centres lie in the walls' heights;
/// - primitives: a voxel is occupied if its centre lies in a solid; other voxels inside
///   the world's bounds are free.
/// Voxels outside the map's bounds are unknown. Then RasterOptions apply: with ignore_below_z
/// = auto the floor found by detectFloor (and what lies below it) becomes free; unknown ->
/// occupied if unknown_is_occupied; every voxel whose lower face is below a numeric
/// ignore_below_z becomes free.
class WorldMap {
 public:
  enum class Source { kOctoMap, kPointCloud, kPrimitives, kGridMap2D };

  /// OctoMap binary tree (.bt) read with octomap::OcTree; nothing is printed. Throws
  /// MapLoadError for a missing, truncated or non-OcTree file.
  static WorldMap loadOctoMap(const std::string& bt_path);
  /// An in-memory MRPT OctoMap: the map loadOctoMap gives for the .bt file it would save.
  /// As MRPT's own serialization and file saving do, this turns the map's leaves to maximum
  /// likelihood and prunes it. Throws MapLoadError for an empty tree.
  static WorldMap fromOctoMap(const mrpt::maps::COctoMap& octomap,
                              const std::string& description = "in-memory octomap");
  /// Text file with one "x y z" point per line (MRPT's CPointsMap text format), or "x y" per
  /// line (a 2D point map, z = 0). Extruded as `extrusion` says.
  static WorldMap loadPointCloud(const std::string& xyz_path, const PointExtrusion& extrusion = {});
  /// Any MRPT point cloud (non-finite points are skipped and counted in description()). With
  /// extrusion.mode kAlways, or kAuto and points spanning at most kFlatMapThickness in z, the
  /// points become walls and description() says so.
  static WorldMap fromPointCloud(const mrpt::maps::CPointsMap& points,
                                 const std::string& description = "point cloud",
                                 const PointExtrusion& extrusion = {});
  /// MRPT simplemap file (.simplemap or .simplemap.gz): its observations are inserted
  /// into a mrpt::maps::CSimplePointsMap at their poses (2D laser scans at the scanner's height).
  static WorldMap loadSimpleMap(const std::string& path, const PointExtrusion& extrusion = {});
  static WorldMap fromSimpleMap(const mrpt::maps::CSimpleMap& simplemap,
                                const std::string& description = "simplemap",
                                const PointExtrusion& extrusion = {});
  /// 2D occupancy grid: a serialized mrpt::maps::COccupancyGridMap2D (.gridmap, .gridmap.gz), or
  /// an image read by COccupancyGridMap2D::loadFromBitmapFile with `image_resolution` [m] per
  /// pixel (its centre at (0, 0)). Extruded as fromGridMap does. Throws MapLoadError.
  static WorldMap loadGridMap(const std::string& path, double ground_z, double wall_height,
                              double image_resolution = 0);
  /// A 2D grid extruded over z in [ground_z, ground_z + wall_height]: a cell whose free
  /// probability is below 0.45 is a wall, above 0.55 free, else unknown; description() says so.
  static WorldMap fromGridMap(const mrpt::maps::COccupancyGridMap2D& grid, double ground_z,
                              double wall_height, const std::string& description = "gridmap");
  /// Primitive world INI file (format in doc/world.md); throws ConfigError.
  static WorldMap loadPrimitives(const std::string& ini_path);
  static WorldMap fromPrimitives(const PrimitiveWorld& world,
                                 const std::string& description = "primitives");
  /// Dispatches on options.source; a relative options.path is resolved against base_dir.
  static WorldMap load(const MapSourceOptions& options, const std::string& base_dir = ".");
  /// Reads [section] (keys of MapSourceOptions) strictly and loads the map it names; a
  /// relative path is resolved against base_dir. Throws ConfigError / MapLoadError.
  static WorldMap fromConfig(const mrpt::config::CConfigFileBase& cfg, const std::string& section,
                             const std::string& base_dir);
  /// Reads [section] of an INI file (strict, with [include] layering) and loads the map
  /// it names; a relative path is taken from the folder of the file that set it.
  static WorldMap loadFromConfigFile(const std::string& ini_path,
                                     const std::string& section = "world");

  Source source() const;
  /// Human-readable summary: source, file, size.
  const std::string& description() const;
  /// [m] extent of the map (known space for octomap, points' box, primitive world bounds).
  mrpt::math::TBoundingBox bounds() const;
  /// True for a 2D map extruded into walls (a gridmap, or flat points).
  bool extruded() const;
  /// [m] leaf size of an octomap, 0 for the other sources.
  double nativeResolution() const;
  /// The primitives (empty unless source() == kPrimitives).
  const PrimitiveWorld& primitives() const;

  /// [m] box of the occupied content (occupied leaves, points, solids) that overlaps the heights
  /// [z_lo, z_hi], cut to them; false when there is none.
  bool contentBounds(mrpt::math::TBoundingBox& box,
                     double z_lo = -std::numeric_limits<double>::infinity(),
                     double z_hi = std::numeric_limits<double>::infinity()) const;
  /// The grid RasterOptions describe (region snapped outwards to multiples of resolution,
  /// so that voxels align with an octomap's leaves of the same size). Throws as rasterize().
  /// region = content: the box of the content within the envelope's heights grown by
  /// content_margin, joined with the envelope (its x and y clamped to the map's bounds) and cut
  /// to those heights; without an envelope, the box of all the content; the map's bounds when
  /// there is neither content nor envelope.
  GridGeometry gridGeometry(const RasterOptions& options,
                            const FlightEnvelope* envelope = nullptr) const;
  /// The dense 3-state grid (rules in the class comment). Throws ConfigError when options
  /// fail validate(), std::invalid_argument (naming the map, the grid size and the bytes) when
  /// the grid would exceed options.max_memory_gb (see GridGeometry::covering). With
  /// ignore_below_z = auto, `floor` (if given) receives what detectFloor found.
  OccupancyGrid rasterize(const RasterOptions& options, FloorDetection* floor = nullptr,
                          const FlightEnvelope* envelope = nullptr) const;

  struct Impl;

 private:
  explicit WorldMap(std::shared_ptr<const Impl> impl) : impl_(std::move(impl)) {}
  std::shared_ptr<const Impl> impl_;
};

/// Reads one section of an INI file (strict, with [include] layering) into RasterOptions;
/// a missing section keeps the defaults. ConfigError names the file, section and key.
RasterOptions loadRasterOptions(const std::string& ini_path, const std::string& section);

}  // namespace cinechaser
