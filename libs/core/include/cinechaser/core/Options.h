#pragma once
// Strict loading of MRPT-INI options: unknown keys, unparsable values and values that
// break a rule are errors that name the section, the key, the value and the rule.
#include <mrpt/config/CConfigFileBase.h>
#include <mrpt/config/CConfigFileMemory.h>
#include <mrpt/config/CLoadableOptions.h>
#include <mrpt/math/TPoint3D.h>

#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace cinechaser {

/// Thrown for any configuration problem; what() names section, key, value and rule.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Base of every stage's options struct.
class StageOptions : public mrpt::config::CLoadableOptions {
 public:
  /// Throws ConfigError naming `section`, the key, its value and the rule broken.
  virtual void validate(const std::string& section) const = 0;
};

/// Checks `cfg`'s `section` against `defaults` (keys and value types taken from
/// defaults.saveToConfigFile), loads `opts` from it and validates it. A missing section
/// keeps the defaults. Throws ConfigError on an unknown key or a value of the wrong type.
void loadOptionsStrict(StageOptions& opts, const mrpt::config::CConfigFileBase& cfg,
                       const std::string& section);

/// Throws ConfigError "[section] key = value: rule" unless `ok`.
template <typename T>
void requireOption(bool ok, const std::string& section, const std::string& key, const T& value,
                   const std::string& rule) {
  if (ok) return;
  std::ostringstream os;
  os << "[" << section << "] " << key << " = " << value << ": " << rule;
  throw ConfigError(os.str());
}

/// Parses "x y z; x y z; ..." (commas or spaces between coordinates) into points.
/// Throws ConfigError naming section and key on malformed or non-finite input.
std::vector<mrpt::math::TPoint3D> parsePointList(const std::string& text, const std::string& section,
                                                 const std::string& key);

/// Parses a list of numbers separated by spaces or commas. Throws ConfigError on bad input.
std::vector<double> parseNumberList(const std::string& text, const std::string& section,
                                    const std::string& key);

/// Loads an INI file into memory, rejecting duplicate sections and duplicate keys
/// (which MRPT would otherwise merge or overwrite silently). Throws ConfigError
/// naming the file and line.
void loadIniFileStrict(const std::string& path, mrpt::config::CConfigFileMemory& out);

/// Loads an INI file strictly (see loadIniFileStrict) with layering: a section
/// `[include]` with key `files = a.ini b.ini` (paths relative to this file's folder) loads
/// those first, in order; this file's keys then override theirs. Include cycles and more
/// than 16 levels are errors. Relative paths of values are NOT rewritten; `out` gets the
/// merged content. `source_dirs` (optional) receives, per "section.key", the folder of the
/// file that set it, so that callers can resolve relative file paths.
void loadLayeredIni(const std::string& path, mrpt::config::CConfigFileMemory& out,
                    std::map<std::string, std::string>* source_dirs = nullptr);

/// Throws ConfigError naming `file` and the known sections when `cfg` has a section that is not
/// in `known` (a typo in a section name must not be ignored).
void requireKnownSections(const mrpt::config::CConfigFileBase& cfg, const std::vector<std::string>& known,
                          const std::string& file);

/// Resolves `path` against `base_dir` unless it is absolute or base_dir is empty.
std::string resolvePath(const std::string& base_dir, const std::string& path);

}  // namespace cinechaser
