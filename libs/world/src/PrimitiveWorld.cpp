#include <cinechaser/core/Options.h>
#include <cinechaser/world/PrimitiveWorld.h>
#include <mrpt/config/CConfigFileMemory.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

namespace cinechaser {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

/// Reads one primitive section strictly: every key must be in the allowed set, numbers
/// must parse completely and be finite. Error text: "<origin>: [section] key = value: rule".
class SectionReader {
 public:
  SectionReader(const mrpt::config::CConfigFileBase& cfg, std::string origin, std::string section)
      : cfg_(cfg), origin_(std::move(origin)), section_(std::move(section)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& value,
                         const std::string& rule) const {
    throw ConfigError(origin_ + ": [" + section_ + "] " + key + " = " + value + ": " + rule);
  }

  /// Rejects keys outside `allowed`.
  void checkKeys(const std::set<std::string>& allowed, const std::string& what) const {
    std::vector<std::string> keys;
    cfg_.getAllKeys(section_, keys);
    for (const auto& raw : keys) {
      const std::string k = trim(raw);
      if (allowed.count(lower(k)) == 0) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        throw ConfigError(origin_ + ": [" + section_ + "] unknown key '" + k + "' for " + what +
                          " (allowed: " + list + ")");
      }
    }
  }

  bool has(const std::string& key) const { return !raw(key).empty(); }

  std::string raw(const std::string& key) const {
    return trim(cfg_.read_string(section_, key, ""));
  }

  /// `n` whitespace-separated finite numbers.
  std::vector<double> numbers(const std::string& key, std::size_t n) const {
    const std::string v = raw(key);
    if (v.empty()) fail(key, "(missing)", "required key");
    return parseNumbers(key, v, v, n);
  }

  /// `n` finite numbers (core's parseNumberList), errors prefixed with the file name.
  std::vector<double> parseNumbers(const std::string& key, const std::string& text,
                                   const std::string& shown, std::size_t n) const {
    std::vector<double> out;
    try {
      out = parseNumberList(text, section_, key);
    } catch (const ConfigError& e) {
      throw ConfigError(origin_ + ": " + e.what());
    }
    if (out.size() != n)
      fail(key, shown,
           "expected " + std::to_string(n) + " number" + (n > 1 ? "s" : "") + ", got " +
               std::to_string(out.size()));
    return out;
  }

  double number(const std::string& key) const { return numbers(key, 1)[0]; }
  double number(const std::string& key, double fallback) const {
    return has(key) ? number(key) : fallback;
  }
  double positive(const std::string& key) const {
    const double d = number(key);
    if (!(d > 0)) fail(key, raw(key), "must be > 0");
    return d;
  }
  std::vector<double> positives(const std::string& key, std::size_t n) const {
    const auto v = numbers(key, n);
    for (double d : v)
      if (!(d > 0)) fail(key, raw(key), "every component must be > 0");
    return v;
  }

 private:
  const mrpt::config::CConfigFileBase& cfg_;
  std::string origin_;
  std::string section_;
};

void checkPositive(const char* what, double v, const std::string& name) {
  if (!(v > 0) || !std::isfinite(v)) {
    std::ostringstream os;
    os << "Primitive '" << name << "': " << what << " must be finite and > 0, got " << v;
    throw std::invalid_argument(os.str());
  }
}

Primitive prism(const std::string& name, Primitive::Type type, double cx, double cy, double height,
                double yaw, double base_z, std::vector<FootprintRect> parts) {
  Primitive p;
  p.name = name;
  p.type = type;
  p.cx = cx;
  p.cy = cy;
  p.yaw = yaw;
  p.base_z = base_z;
  p.top_z = base_z + height;
  p.parts = std::move(parts);
  return p;
}

}  // namespace

// ---------------------------------------------------------------- Primitive

bool Primitive::contains(const mrpt::math::TPoint3D& p) const {
  if (p.z < base_z || p.z > top_z) return false;
  const double dx = p.x - cx, dy = p.y - cy;
  if (type == Type::kCylinder) return dx * dx + dy * dy <= radius * radius;
  const double c = std::cos(yaw), s = std::sin(yaw);
  const double lx = c * dx + s * dy, ly = -s * dx + c * dy;
  for (const auto& r : parts)
    if (std::abs(lx - r.cx) <= 0.5 * r.sx && std::abs(ly - r.cy) <= 0.5 * r.sy) return true;
  return false;
}

mrpt::math::TBoundingBox Primitive::boundingBox() const {
  if (type == Type::kCylinder)
    return {{cx - radius, cy - radius, base_z}, {cx + radius, cy + radius, top_z}};
  const double c = std::cos(yaw), s = std::sin(yaw);
  auto bb = mrpt::math::TBoundingBox::PlusMinusInfinity();
  for (const auto& r : parts) {
    for (int corner = 0; corner < 4; ++corner) {
      const double lx = r.cx + ((corner & 1) ? 0.5 : -0.5) * r.sx;
      const double ly = r.cy + ((corner & 2) ? 0.5 : -0.5) * r.sy;
      const double x = cx + c * lx - s * ly, y = cy + s * lx + c * ly;
      bb.updateWithPoint({x, y, base_z});
      bb.updateWithPoint({x, y, top_z});
    }
  }
  return bb;
}

bool Primitive::isConvex() const {
  return type == Type::kBox || type == Type::kCylinder || type == Type::kGround;
}

std::string Primitive::typeName(Type t) {
  switch (t) {
    case Type::kBox:
      return "box";
    case Type::kCylinder:
      return "cylinder";
    case Type::kL:
      return "L";
    case Type::kU:
      return "U";
    case Type::kT:
      return "T";
    case Type::kCompound:
      return "compound";
    case Type::kGround:
      return "ground";
  }
  return "?";
}

// ---------------------------------------------------------------- builders

Primitive PrimitiveWorld::box(const std::string& name, double cx, double cy, double sx, double sy,
                              double height, double yaw, double base_z) {
  return prism(name, Primitive::Type::kBox, cx, cy, height, yaw, base_z, {{0, 0, sx, sy}});
}

Primitive PrimitiveWorld::cylinder(const std::string& name, double cx, double cy, double radius,
                                   double height, double base_z) {
  Primitive p = prism(name, Primitive::Type::kCylinder, cx, cy, height, 0, base_z, {});
  p.radius = radius;
  return p;
}

Primitive PrimitiveWorld::lShape(const std::string& name, double cx, double cy, double sx,
                                 double sy, double t, double height, double yaw, double base_z) {
  return prism(name, Primitive::Type::kL, cx, cy, height, yaw, base_z,
               {{0, -0.5 * sy + 0.5 * t, sx, t}, {-0.5 * sx + 0.5 * t, 0, t, sy}});
}

Primitive PrimitiveWorld::uShape(const std::string& name, double cx, double cy, double sx,
                                 double sy, double t, double height, double yaw, double base_z) {
  return prism(name, Primitive::Type::kU, cx, cy, height, yaw, base_z,
               {{0, -0.5 * sy + 0.5 * t, sx, t},
                {-0.5 * sx + 0.5 * t, 0, t, sy},
                {0.5 * sx - 0.5 * t, 0, t, sy}});
}

Primitive PrimitiveWorld::tShape(const std::string& name, double cx, double cy, double sx,
                                 double sy, double t, double height, double yaw, double base_z) {
  return prism(name, Primitive::Type::kT, cx, cy, height, yaw, base_z,
               {{0, 0.5 * sy - 0.5 * t, sx, t}, {0, 0, t, sy}});
}

Primitive PrimitiveWorld::ground(const std::string& name, double min_x, double min_y, double max_x,
                                 double max_y, double z, double thickness) {
  return prism(name, Primitive::Type::kGround, 0.5 * (min_x + max_x), 0.5 * (min_y + max_y),
               thickness, 0, z - thickness, {{0, 0, max_x - min_x, max_y - min_y}});
}

// ---------------------------------------------------------------- PrimitiveWorld

void PrimitiveWorld::add(const Primitive& p) {
  checkPositive("height", p.top_z - p.base_z, p.name);
  if (!std::isfinite(p.cx) || !std::isfinite(p.cy) || !std::isfinite(p.yaw) ||
      !std::isfinite(p.base_z))
    throw std::invalid_argument("Primitive '" + p.name + "': pose must be finite");
  if (p.type == Primitive::Type::kCylinder) {
    checkPositive("radius", p.radius, p.name);
  } else {
    if (p.parts.empty())
      throw std::invalid_argument("Primitive '" + p.name + "': footprint has no rectangle");
    for (const auto& r : p.parts) {
      checkPositive("footprint rectangle size x", r.sx, p.name);
      checkPositive("footprint rectangle size y", r.sy, p.name);
    }
  }
  primitives_.push_back(p);
}

void PrimitiveWorld::setBounds(const mrpt::math::TBoundingBox& b) {
  if (!(b.max.x > b.min.x && b.max.y > b.min.y && b.max.z > b.min.z))
    throw std::invalid_argument(
        "PrimitiveWorld bounds must have max > min on every axis, got min=" + b.min.asString() +
        " max=" + b.max.asString());
  bounds_ = b;
  has_bounds_ = true;
}

mrpt::math::TBoundingBox PrimitiveWorld::bounds() const {
  if (has_bounds_) return bounds_;
  if (primitives_.empty()) return {{0, 0, 0}, {0, 0, 0}};
  auto bb = primitives_.front().boundingBox();
  for (const auto& p : primitives_) bb = bb.unionWith(p.boundingBox());
  return bb;
}

bool PrimitiveWorld::occupied(const mrpt::math::TPoint3D& p) const {
  for (const auto& s : primitives_)
    if (s.contains(p)) return true;
  return false;
}

PrimitiveWorld PrimitiveWorld::loadFromFile(const std::string& ini_path) {
  mrpt::config::CConfigFileMemory cfg;
  loadIniFileStrict(ini_path, cfg);
  return fromConfig(cfg, ini_path);
}

PrimitiveWorld PrimitiveWorld::fromConfig(const mrpt::config::CConfigFileBase& cfg,
                                          const std::string& origin) {
  using Type = Primitive::Type;
  static const std::map<std::string, Type> kTypes = {
      {"box", Type::kBox}, {"cylinder", Type::kCylinder}, {"l", Type::kL},          {"u", Type::kU},
      {"t", Type::kT},     {"compound", Type::kCompound}, {"ground", Type::kGround}};
  const std::set<std::string> prism_keys = {"type", "center", "height", "base_z"};
  auto with = [&](std::set<std::string> extra) {
    extra.insert(prism_keys.begin(), prism_keys.end());
    return extra;
  };
  const std::map<Type, std::set<std::string>> allowed = {
      {Type::kBox, with({"size", "yaw_deg"})},
      {Type::kCylinder, with({"radius"})},
      {Type::kL, with({"size", "thickness", "yaw_deg"})},
      {Type::kU, with({"size", "thickness", "yaw_deg"})},
      {Type::kT, with({"size", "thickness", "yaw_deg"})},
      {Type::kCompound, with({"parts", "yaw_deg"})},
      {Type::kGround, {"type", "z", "thickness", "min", "max"}}};

  PrimitiveWorld world;
  std::vector<std::string> sections;
  cfg.getAllSections(sections);
  for (const auto& raw_section : sections) {
    const std::string section = trim(raw_section);
    if (section.empty()) continue;
    SectionReader r(cfg, origin, section);
    if (lower(section) == "bounds") {
      r.checkKeys({"min", "max"}, "[bounds]");
      const auto lo = r.numbers("min", 3), hi = r.numbers("max", 3);
      if (!(hi[0] > lo[0] && hi[1] > lo[1] && hi[2] > lo[2]))
        r.fail("max", r.raw("max"), "must exceed min = " + r.raw("min") + " on every axis");
      world.setBounds({{lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}});
      continue;
    }
    const std::string type_text = r.raw("type");
    if (type_text.empty())
      r.fail("type", "(missing)", "required key (box, cylinder, L, U, T, compound, ground)");
    const auto it = kTypes.find(lower(type_text));
    if (it == kTypes.end())
      r.fail("type", type_text,
             "unknown type (expected box, cylinder, L, U, T, compound or ground)");
    const Type type = it->second;
    r.checkKeys(allowed.at(type), "type " + Primitive::typeName(type));

    if (type == Type::kGround) {
      const double z = r.number("z", 0.0);
      const double thickness = r.has("thickness") ? r.positive("thickness") : 0.2;
      const auto lo = r.numbers("min", 2), hi = r.numbers("max", 2);
      if (!(hi[0] > lo[0] && hi[1] > lo[1]))
        r.fail("max", r.raw("max"), "must exceed min = " + r.raw("min") + " on both axes");
      world.add(ground(section, lo[0], lo[1], hi[0], hi[1], z, thickness));
      continue;
    }

    const auto c = r.numbers("center", 2);
    const double height = r.positive("height");
    const double base_z = r.number("base_z", 0.0);
    const double yaw = r.number("yaw_deg", 0.0) * kPi / 180.0;
    switch (type) {
      case Type::kBox: {
        const auto s = r.positives("size", 2);
        world.add(box(section, c[0], c[1], s[0], s[1], height, yaw, base_z));
        break;
      }
      case Type::kCylinder:
        world.add(cylinder(section, c[0], c[1], r.positive("radius"), height, base_z));
        break;
      case Type::kL:
      case Type::kU:
      case Type::kT: {
        const auto s = r.positives("size", 2);
        const double t = r.positive("thickness");
        const double arms = type == Type::kU ? 2 * t : t;
        if (!(arms < s[0] && t < s[1]))
          r.fail("thickness", r.raw("thickness"),
                 std::string("must be below size y and ") + (type == Type::kU ? "half of " : "") +
                     "size x (size = " + r.raw("size") + ")");
        if (type == Type::kL)
          world.add(lShape(section, c[0], c[1], s[0], s[1], t, height, yaw, base_z));
        if (type == Type::kU)
          world.add(uShape(section, c[0], c[1], s[0], s[1], t, height, yaw, base_z));
        if (type == Type::kT)
          world.add(tShape(section, c[0], c[1], s[0], s[1], t, height, yaw, base_z));
        break;
      }
      case Type::kCompound: {
        const std::string text = r.raw("parts");
        if (text.empty())
          r.fail("parts", "(missing)", "required key: 'cx cy sx sy; cx cy sx sy; ...'");
        std::vector<FootprintRect> rects;
        std::istringstream is(text);
        std::string item;
        while (std::getline(is, item, ';')) {
          const auto v = r.parseNumbers("parts", item, text, 4);
          if (!(v[2] > 0 && v[3] > 0))
            r.fail("parts", text, "rectangle '" + trim(item) + "': sizes must be > 0");
          rects.push_back({v[0], v[1], v[2], v[3]});
        }
        world.add(prism(section, Type::kCompound, c[0], c[1], height, yaw, base_z, rects));
        break;
      }
      case Type::kGround:
        break;
    }
  }
  if (world.primitives().empty())
    throw ConfigError(
        origin +
        ": no primitive sections (each needs 'type = box|cylinder|L|U|T|compound|ground')");
  return world;
}

}  // namespace cinechaser
