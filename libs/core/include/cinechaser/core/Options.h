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
#include <utility>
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

/// The allowed values of an enum option and their INI spelling, e.g.
/// `{{Mode::kFast, "fast"}, {Mode::kExact, "exact"}}`.
template <typename E>
using ChoiceNames = std::vector<std::pair<E, const char*>>;

/// "a | b | c": the spellings of `names`, in order.
template <typename E>
std::string choiceList(const ChoiceNames<E>& names) {
  std::string out;
  for (const auto& [value, name] : names) out += (out.empty() ? "" : " | ") + std::string(name);
  return out;
}

/// The spelling of `value`; throws std::invalid_argument when `names` lacks it.
template <typename E>
const char* choiceName(E value, const ChoiceNames<E>& names) {
  for (const auto& [v, name] : names)
    if (v == value) return name;
  throw std::invalid_argument("choiceName: value not in the list " + choiceList(names));
}

/// The value spelled `text` (exactly); throws ConfigError "[section] key = text: must be one
/// of a | b | c" for any other text.
template <typename E>
E parseChoice(const std::string& text, const ChoiceNames<E>& names, const std::string& section,
              const std::string& key) {
  for (const auto& [value, name] : names)
    if (text == name) return value;
  requireOption(false, section, key, text, "must be one of " + choiceList(names));
  return names.front().first;  // not reached
}

/// Reads `key` of `section` as one of `names` into `value` (kept when the key is absent).
template <typename E>
void loadChoice(const mrpt::config::CConfigFileBase& cfg, const std::string& section,
                const std::string& key, E& value, const ChoiceNames<E>& names) {
  const std::string text = cfg.read_string(section, key, choiceName(value, names));
  value = parseChoice(text, names, section, key);
}

/// Writes `value` as its spelling, with the comment `comment` (as MRPT_SAVE_CONFIG_VAR_COMMENT).
template <typename E>
void saveChoice(mrpt::config::CConfigFileBase& cfg, const std::string& section,
                const std::string& key, E value, const ChoiceNames<E>& names,
                const std::string& comment) {
  cfg.write(section, key, std::string(choiceName(value, names)),
            mrpt::config::MRPT_SAVE_NAME_PADDING(), mrpt::config::MRPT_SAVE_VALUE_PADDING(),
            comment);
}

/// Parses "x y z; x y z; ..." (commas or spaces between coordinates) into points.
/// Throws ConfigError naming section and key on malformed or non-finite input.
std::vector<mrpt::math::TPoint3D> parsePointList(const std::string& text,
                                                 const std::string& section,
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
void requireKnownSections(const mrpt::config::CConfigFileBase& cfg,
                          const std::vector<std::string>& known, const std::string& file);

/// Resolves `path` against `base_dir` unless it is absolute or base_dir is empty.
std::string resolvePath(const std::string& base_dir, const std::string& path);

}  // namespace cinechaser
