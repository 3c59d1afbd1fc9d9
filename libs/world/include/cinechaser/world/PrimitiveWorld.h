#pragma once
// A world made of geometric primitives (buildings on a ground plane), loaded from an INI
// file. The format is documented in doc/world.md ("Primitive worlds").
#include <mrpt/config/CConfigFileBase.h>
#include <mrpt/math/TBoundingBox.h>
#include <mrpt/math/TPoint3D.h>

#include <string>
#include <vector>

namespace cinechaser {

/// Axis-aligned rectangle in a primitive's local footprint frame.
struct FootprintRect {
  double cx = 0, cy = 0;  ///< [m] centre in the local frame
  double sx = 0, sy = 0;  ///< [m] extent along the local x, y axes
};

/// One solid: a vertical prism {p : R(-yaw)(p.xy - centre) in footprint, base_z <= p.z <= top_z}.
/// The footprint is a union of rectangles (box, L, U, T, compound, ground) or a disc (cylinder).
struct Primitive {
  enum class Type { kBox, kCylinder, kL, kU, kT, kCompound, kGround };

  std::string name;  ///< the INI section
  Type type = Type::kBox;
  double cx = 0, cy = 0;             ///< [m] footprint centre in the world frame
  double yaw = 0;                    ///< [rad] rotation of the footprint about +z
  double base_z = 0, top_z = 0;      ///< [m] vertical extent
  double radius = 0;                 ///< [m] cylinder only
  std::vector<FootprintRect> parts;  ///< footprint rectangles (all types but cylinder)

  /// True when p lies in the solid (closed set).
  bool contains(const mrpt::math::TPoint3D& p) const;
  /// Tight axis-aligned bounding box.
  mrpt::math::TBoundingBox boundingBox() const;
  /// False for L, U, T and compound shapes.
  bool isConvex() const;
  /// "box", "cylinder", "L", "U", "T", "compound" or "ground".
  static std::string typeName(Type t);
};

/// The primitives of one world plus its extent (free space included).
class PrimitiveWorld {
 public:
  /// Reads an INI file (duplicate sections/keys rejected); throws ConfigError naming the
  /// file, section, key and value of the first problem.
  static PrimitiveWorld loadFromFile(const std::string& ini_path);
  /// Same from an already parsed configuration; `origin` names it in error messages.
  static PrimitiveWorld fromConfig(const mrpt::config::CConfigFileBase& cfg,
                                   const std::string& origin);

  /// Adds a solid; throws std::invalid_argument if its dimensions are not positive and finite.
  void add(const Primitive& p);
  /// Sets the extent explicitly (otherwise the union of the solids' boxes).
  void setBounds(const mrpt::math::TBoundingBox& b);

  const std::vector<Primitive>& primitives() const { return primitives_; }
  /// [m] the [bounds] section if given, else the union of the solids' bounding boxes.
  mrpt::math::TBoundingBox bounds() const;
  /// True when p lies in any solid.
  bool occupied(const mrpt::math::TPoint3D& p) const;

  /// Builders (yaw in radians; centre = footprint centre; base at `base_z`).
  static Primitive box(const std::string& name, double cx, double cy, double sx, double sy,
                       double height, double yaw = 0, double base_z = 0);
  static Primitive cylinder(const std::string& name, double cx, double cy, double radius,
                            double height, double base_z = 0);
  /// L: an arm along the local -y edge and one along the local -x edge, each `thickness` wide.
  static Primitive lShape(const std::string& name, double cx, double cy, double sx, double sy,
                          double thickness, double height, double yaw = 0, double base_z = 0);
  /// U: a base along the local -y edge and two arms along the +-x edges; open towards +y.
  static Primitive uShape(const std::string& name, double cx, double cy, double sx, double sy,
                          double thickness, double height, double yaw = 0, double base_z = 0);
  /// T: a bar along the local +y edge and a stem of width `thickness` along the local y axis.
  static Primitive tShape(const std::string& name, double cx, double cy, double sx, double sy,
                          double thickness, double height, double yaw = 0, double base_z = 0);
  /// Ground slab [min.x,max.x] x [min.y,max.y] x [z - thickness, z].
  static Primitive ground(const std::string& name, double min_x, double min_y, double max_x,
                          double max_y, double z, double thickness);

 private:
  std::vector<Primitive> primitives_;
  bool has_bounds_ = false;
  mrpt::math::TBoundingBox bounds_;
};

}  // namespace cinechaser
