#pragma once
// A small strict JSON parser (RFC 8259) for checking written files: no NaN/Infinity, no
// trailing commas, no duplicate keys, no trailing garbage. Throws std::runtime_error.
#include <cctype>
#include <cstdlib>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace cinechaser::testing {

struct Json {
  enum class Type { kNull, kBool, kNumber, kString, kArray, kObject } type = Type::kNull;
  bool boolean = false;
  double number = 0;
  std::string string;
  std::vector<Json> array;
  std::map<std::string, Json> object;
  std::vector<std::string> key_order;

  const Json& at(const std::string& k) const {
    const auto it = object.find(k);
    if (type != Type::kObject || it == object.end()) throw std::runtime_error("no key '" + k + "'");
    return it->second;
  }
  bool has(const std::string& k) const { return type == Type::kObject && object.count(k) > 0; }
};

class StrictJsonParser {
 public:
  static Json parse(const std::string& text) {
    StrictJsonParser p(text);
    p.ws();
    Json v = p.value();
    p.ws();
    if (p.i_ != text.size()) p.fail("trailing characters");
    return v;
  }

 private:
  explicit StrictJsonParser(const std::string& t) : t_(t) {}
  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error("JSON error at offset " + std::to_string(i_) + ": " + what);
  }
  void ws() {
    while (i_ < t_.size() && (t_[i_] == ' ' || t_[i_] == '\t' || t_[i_] == '\n' || t_[i_] == '\r'))
      ++i_;
  }
  char peek() const { return i_ < t_.size() ? t_[i_] : '\0'; }
  void expect(char c) {
    if (peek() != c) fail(std::string("expected '") + c + "'");
    ++i_;
  }
  void literal(const char* s) {
    for (; *s; ++s) expect(*s);
  }
  Json value() {
    Json v;
    const char c = peek();
    if (c == '{') return object();
    if (c == '[') return array();
    if (c == '"') {
      v.type = Json::Type::kString;
      v.string = str();
    } else if (c == 't') {
      literal("true");
      v.type = Json::Type::kBool;
      v.boolean = true;
    } else if (c == 'f') {
      literal("false");
      v.type = Json::Type::kBool;
    } else if (c == 'n') {
      literal("null");
    } else if (c == '-' || std::isdigit(static_cast<unsigned char>(c))) {
      v.type = Json::Type::kNumber;
      v.number = num();
    } else {
      fail("unexpected character");
    }
    return v;
  }
  double num() {
    const std::size_t s = i_;
    if (peek() == '-') ++i_;
    if (peek() == '0')
      ++i_;
    else if (std::isdigit(static_cast<unsigned char>(peek())))
      while (std::isdigit(static_cast<unsigned char>(peek()))) ++i_;
    else
      fail("bad number");
    if (peek() == '.') {
      ++i_;
      if (!std::isdigit(static_cast<unsigned char>(peek()))) fail("bad fraction");
      while (std::isdigit(static_cast<unsigned char>(peek()))) ++i_;
    }
    if (peek() == 'e' || peek() == 'E') {
      ++i_;
      if (peek() == '+' || peek() == '-') ++i_;
      if (!std::isdigit(static_cast<unsigned char>(peek()))) fail("bad exponent");
      while (std::isdigit(static_cast<unsigned char>(peek()))) ++i_;
    }
    return std::strtod(t_.substr(s, i_ - s).c_str(), nullptr);
  }
  std::string str() {
    expect('"');
    std::string out;
    for (;;) {
      if (i_ >= t_.size()) fail("unterminated string");
      const char c = t_[i_++];
      if (c == '"') return out;
      if (static_cast<unsigned char>(c) < 0x20) fail("control character in string");
      if (c != '\\') {
        out += c;
        continue;
      }
      const char e = peek();
      ++i_;
      switch (e) {
        case '"':
        case '\\':
        case '/':
          out += e;
          break;
        case 'b':
          out += '\b';
          break;
        case 'f':
          out += '\f';
          break;
        case 'n':
          out += '\n';
          break;
        case 'r':
          out += '\r';
          break;
        case 't':
          out += '\t';
          break;
        case 'u': {
          if (i_ + 4 > t_.size()) fail("bad \\u escape");
          const long cp = std::strtol(t_.substr(i_, 4).c_str(), nullptr, 16);
          i_ += 4;
          if (cp >= 0x80) fail("non-ASCII \\u escapes not supported by this checker");
          out += static_cast<char>(cp);
          break;
        }
        default:
          fail("bad escape");
      }
    }
  }
  Json array() {
    Json v;
    v.type = Json::Type::kArray;
    expect('[');
    ws();
    if (peek() == ']') {
      ++i_;
      return v;
    }
    for (;;) {
      ws();
      v.array.push_back(value());
      ws();
      if (peek() == ',') {
        ++i_;
        continue;
      }
      expect(']');
      return v;
    }
  }
  Json object() {
    Json v;
    v.type = Json::Type::kObject;
    expect('{');
    ws();
    if (peek() == '}') {
      ++i_;
      return v;
    }
    for (;;) {
      ws();
      const std::string k = str();
      ws();
      expect(':');
      ws();
      if (v.object.count(k)) fail("duplicate key '" + k + "'");
      v.object[k] = value();
      v.key_order.push_back(k);
      ws();
      if (peek() == ',') {
        ++i_;
        continue;
      }
      expect('}');
      return v;
    }
  }
  const std::string& t_;
  std::size_t i_ = 0;
};

}  // namespace cinechaser::testing
