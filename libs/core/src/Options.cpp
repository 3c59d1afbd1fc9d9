#include <cinechaser/core/Options.h>
#include <mrpt/config/CConfigFileMemory.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <vector>

namespace cinechaser {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

bool parsesAsNumber(const std::string& s) {
  if (s.empty()) return false;
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  return end && *end == '\0';
}

// MRPT writes integers as plain digits and doubles with a decimal point ("%f" / "%e"), so a
// default written as digits marks an integer key.
bool isIntegerText(const std::string& s) {
  std::size_t i = (!s.empty() && (s[0] == '+' || s[0] == '-')) ? 1 : 0;
  if (i == s.size()) return false;
  for (; i < s.size(); ++i)
    if (!std::isdigit(static_cast<unsigned char>(s[i]))) return false;
  return true;
}

// "+007" -> "7", "-0" -> "0": the text an integer is saved as.
std::string canonicalInteger(const std::string& s) {
  const bool neg = s[0] == '-';
  std::size_t i = (s[0] == '+' || s[0] == '-') ? 1 : 0;
  while (i + 1 < s.size() && s[i] == '0') ++i;
  const std::string digits = s.substr(i);
  return neg && digits != "0" ? "-" + digits : digits;
}

bool isBoolWord(const std::string& s) {
  static const std::set<std::string> words = {"true", "false", "yes", "no", "on", "off"};
  return words.count(lower(s)) > 0;
}

// Values as written by MRPT may carry a trailing "// comment".
std::string stripComment(const std::string& v) {
  const auto p = v.find("//");
  return trim(p == std::string::npos ? v : v.substr(0, p));
}

}  // namespace

void loadOptionsStrict(StageOptions& opts, const mrpt::config::CConfigFileBase& cfg,
                       const std::string& section) {
  mrpt::config::CConfigFileMemory defaults_cfg;
  opts.saveToConfigFile(defaults_cfg, section);
  std::vector<std::string> known;
  defaults_cfg.getAllKeys(section, known);
  std::map<std::string, std::string> known_values;
  for (auto& k : known) {
    known_values[lower(trim(k))] = stripComment(defaults_cfg.read_string(section, k, ""));
    k = trim(k);
  }

  std::map<std::string, std::pair<std::string, std::string>> integer_values;  // key: (name, value)
  if (cfg.sectionExists(section)) {
    std::vector<std::string> keys;
    cfg.getAllKeys(section, keys);
    for (const auto& raw_key : keys) {
      const std::string k = trim(raw_key);
      const auto it = known_values.find(lower(k));
      if (it == known_values.end()) {
        std::string list;
        for (const auto& kk : known) list += (list.empty() ? "" : ", ") + kk;
        throw ConfigError("[" + section + "] unknown key '" + k + "' (known keys: " + list + ")");
      }
      const std::string v = stripComment(cfg.read_string(section, raw_key, ""));
      const std::string& def = it->second;
      if (v.empty()) throw ConfigError("[" + section + "] " + k + " has an empty value");
      // MRPT saves a bool as true/false: a default spelled otherwise ("off") is a word choice.
      const bool def_bool = def == "true" || def == "false";
      if (def_bool && !(isBoolWord(v) || v == "0" || v == "1"))
        throw ConfigError("[" + section + "] " + k + " = " + v + ": expected true or false");
      if (!def_bool && isIntegerText(def)) {
        if (!isIntegerText(v))
          throw ConfigError("[" + section + "] " + k + " = " + v + ": expected an integer");
        integer_values[it->first] = {k, canonicalInteger(v)};
      } else if (!def_bool && parsesAsNumber(def) && !parsesAsNumber(v)) {
        throw ConfigError("[" + section + "] " + k + " = " + v + ": expected a number");
      }
    }
  }
  opts.loadFromConfigFile(cfg, section);
  if (!integer_values.empty()) {
    // An integer that does not fit the field's type comes back changed (wrapped or clamped).
    mrpt::config::CConfigFileMemory loaded_cfg;
    opts.saveToConfigFile(loaded_cfg, section);
    std::vector<std::string> loaded_keys;
    loaded_cfg.getAllKeys(section, loaded_keys);
    for (const auto& lk : loaded_keys) {
      const auto it = integer_values.find(lower(trim(lk)));
      if (it == integer_values.end()) continue;
      const std::string got = stripComment(loaded_cfg.read_string(section, lk, ""));
      if (got != it->second.second)
        throw ConfigError("[" + section + "] " + it->second.first + " = " + it->second.second +
                          ": out of the range of this integer key (read as " + got + ")");
    }
  }
  opts.validate(section);
}

std::vector<double> parseNumberList(const std::string& text, const std::string& section,
                                    const std::string& key) {
  std::vector<double> out;
  std::string t = text;
  for (char& ch : t)
    if (ch == ',' || ch == '\t') ch = ' ';
  std::istringstream is(t);
  std::string tok;
  while (is >> tok) {
    char* end = nullptr;
    const double v = std::strtod(tok.c_str(), &end);
    if (!end || *end != '\0' || !std::isfinite(v))
      throw ConfigError("[" + section + "] " + key + " = " + text + ": '" + tok +
                        "' is not a finite number");
    out.push_back(v);
  }
  return out;
}

std::vector<mrpt::math::TPoint3D> parsePointList(const std::string& text,
                                                 const std::string& section,
                                                 const std::string& key) {
  std::vector<mrpt::math::TPoint3D> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const auto semi = text.find(';', start);
    const std::string part =
        trim(text.substr(start, semi == std::string::npos ? std::string::npos : semi - start));
    if (!part.empty()) {
      const auto v = parseNumberList(part, section, key);
      if (v.size() != 3)
        throw ConfigError("[" + section + "] " + key + ": point '" + part +
                          "' must have 3 coordinates, has " + std::to_string(v.size()));
      out.push_back({v[0], v[1], v[2]});
    }
    if (semi == std::string::npos) break;
    start = semi + 1;
  }
  return out;
}

void loadIniFileStrict(const std::string& path, mrpt::config::CConfigFileMemory& out) {
  std::ifstream f(path);
  if (!f) throw ConfigError("cannot open configuration file '" + path + "'");
  std::string line, text, section;
  std::set<std::string> sections;
  std::set<std::string> keys_in_section;
  int lineno = 0;
  while (std::getline(f, line)) {
    ++lineno;
    text += line + "\n";
    std::string t = trim(line);
    if (t.empty() || t[0] == ';' || t[0] == '#' || t.rfind("//", 0) == 0) continue;
    if (t[0] == '[') {
      const auto close = t.find(']');
      if (close == std::string::npos)
        throw ConfigError(path + ":" + std::to_string(lineno) + ": malformed section header '" + t +
                          "'");
      section = trim(t.substr(1, close - 1));
      if (!sections.insert(lower(section)).second)
        throw ConfigError(path + ":" + std::to_string(lineno) + ": duplicate section [" + section +
                          "]");
      keys_in_section.clear();
      continue;
    }
    const auto eq = t.find('=');
    if (eq == std::string::npos)
      throw ConfigError(path + ":" + std::to_string(lineno) + ": expected 'key = value', got '" +
                        t + "'");
    const std::string key = trim(t.substr(0, eq));
    if (key.empty()) throw ConfigError(path + ":" + std::to_string(lineno) + ": empty key");
    if (!keys_in_section.insert(lower(key)).second)
      throw ConfigError(path + ":" + std::to_string(lineno) + ": duplicate key '" + key + "' in [" +
                        section + "]");
  }
  if (f.bad()) throw ConfigError("error reading configuration file '" + path + "'");
  out.setContent(text);
}

std::string resolvePath(const std::string& base_dir, const std::string& path) {
  if (path.empty() || path[0] == '/' || base_dir.empty()) return path;
  return base_dir + "/" + path;
}

namespace {

std::string dirOf(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string(".") : path.substr(0, slash);
}

void loadLayeredImpl(const std::string& path, mrpt::config::CConfigFileMemory& out,
                     std::map<std::string, std::string>* source_dirs,
                     std::vector<std::string>& stack) {
  if (stack.size() > 16) throw ConfigError("'" + path + "': more than 16 levels of [include]");
  if (std::find(stack.begin(), stack.end(), path) != stack.end())
    throw ConfigError("'" + path + "': [include] cycle");
  stack.push_back(path);
  mrpt::config::CConfigFileMemory own;
  loadIniFileStrict(path, own);
  const std::string dir = dirOf(path);
  if (own.sectionExists("include")) {
    std::vector<std::string> keys;
    own.getAllKeys("include", keys);
    for (const auto& k : keys)
      if (trim(k) != "files")
        throw ConfigError("'" + path + "': [include] unknown key '" + trim(k) +
                          "' (known keys: files)");
    std::istringstream files(own.read_string("include", "files", ""));
    std::string f;
    while (files >> f) loadLayeredImpl(resolvePath(dir, f), out, source_dirs, stack);
  }
  std::vector<std::string> sections;
  own.getAllSections(sections);
  for (const auto& sec : sections) {
    if (sec == "include") continue;
    std::vector<std::string> keys;
    own.getAllKeys(sec, keys);
    for (const auto& k : keys) {
      const std::string key = trim(k);
      out.write(sec, key, stripComment(own.read_string(sec, k, "")));
      if (source_dirs) (*source_dirs)[sec + "." + key] = dir;
    }
  }
  stack.pop_back();
}

}  // namespace

void loadLayeredIni(const std::string& path, mrpt::config::CConfigFileMemory& out,
                    std::map<std::string, std::string>* source_dirs) {
  std::vector<std::string> stack;
  loadLayeredImpl(path, out, source_dirs, stack);
}

void requireKnownSections(const mrpt::config::CConfigFileBase& cfg,
                          const std::vector<std::string>& known, const std::string& file) {
  std::vector<std::string> sections;
  cfg.getAllSections(sections);
  for (const auto& s : sections)
    if (!s.empty() && std::find(known.begin(), known.end(), s) == known.end()) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      throw ConfigError((file.empty() ? "" : file + ": ") + "unknown section [" + s +
                        "] (known sections: " + list + ")");
    }
}

}  // namespace cinechaser
