// A small strict JSON reader for the test data (RFC 8259: objects, arrays, strings, numbers,
// true/false/null). Numbers are parsed with strtod, so the shortest round-trip decimals of the
// reference files give back the exact float64 bits. The reference files write non-finite
// numbers as the strings "NaN", "Infinity" and "-Infinity"; Value::number() accepts those.
// Test-only code: it throws std::runtime_error on malformed input.
#pragma once

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace microkf_test {
namespace json {

class Value {
public:
  enum class Kind { null, boolean, number, string, array, object };

  Kind kind() const { return kind_; }
  bool is_null() const { return kind_ == Kind::null; }
  bool is_number() const { return kind_ == Kind::number; }
  bool is_string() const { return kind_ == Kind::string; }
  bool is_array() const { return kind_ == Kind::array; }
  bool is_object() const { return kind_ == Kind::object; }

  bool boolean() const {
    expect(Kind::boolean, "boolean");
    return boolean_;
  }
  /// A number, or one of the strings "NaN", "Infinity", "-Infinity".
  double number() const {
    if (kind_ == Kind::string) {
      if (string_ == "NaN") return std::numeric_limits<double>::quiet_NaN();
      if (string_ == "Infinity") return std::numeric_limits<double>::infinity();
      if (string_ == "-Infinity") return -std::numeric_limits<double>::infinity();
    }
    expect(Kind::number, "number");
    return number_;
  }
  const std::string& string() const {
    expect(Kind::string, "string");
    return string_;
  }
  std::size_t size() const {
    if (kind_ == Kind::array) return array_.size();
    if (kind_ == Kind::object) return object_.size();
    throw std::runtime_error("json: size() of a scalar");
  }
  const Value& operator[](std::size_t i) const {
    expect(Kind::array, "array");
    if (i >= array_.size()) throw std::runtime_error("json: index out of range");
    return array_[i];
  }
  bool has(const std::string& key) const {
    expect(Kind::object, "object");
    for (const auto& kv : object_) {
      if (kv.first == key) return true;
    }
    return false;
  }
  const Value& operator[](const std::string& key) const {
    expect(Kind::object, "object");
    for (const auto& kv : object_) {
      if (kv.first == key) return kv.second;
    }
    throw std::runtime_error("json: missing key \"" + key + "\"");
  }
  const std::vector<std::pair<std::string, Value>>& items() const {
    expect(Kind::object, "object");
    return object_;
  }

private:
  friend class Parser;
  void expect(Kind k, const char* what) const {
    if (kind_ != k) throw std::runtime_error(std::string("json: value is not a ") + what);
  }
  Kind kind_ = Kind::null;
  bool boolean_ = false;
  double number_ = 0.0;
  std::string string_;
  std::vector<Value> array_;
  std::vector<std::pair<std::string, Value>> object_;
};

class Parser {
public:
  explicit Parser(const std::string& text) : s_(text) {}

  Value parse_document() {
    Value v = parse_value(0);
    skip_ws();
    if (pos_ != s_.size()) fail("trailing characters after the document");
    return v;
  }

private:
  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error("json: " + what + " at offset " + std::to_string(pos_));
  }
  void skip_ws() {
    while (pos_ < s_.size() &&
           (s_[pos_] == ' ' || s_[pos_] == '\t' || s_[pos_] == '\n' || s_[pos_] == '\r')) {
      ++pos_;
    }
  }
  char peek() {
    skip_ws();
    if (pos_ >= s_.size()) fail("unexpected end of input");
    return s_[pos_];
  }
  void expect_char(char c) {
    if (peek() != c) fail(std::string("expected '") + c + "'");
    ++pos_;
  }
  void expect_word(const char* w) {
    for (const char* p = w; *p; ++p, ++pos_) {
      if (pos_ >= s_.size() || s_[pos_] != *p) fail(std::string("expected ") + w);
    }
  }

  Value parse_value(int depth) {
    if (depth > 64) fail("nesting too deep");
    Value v;
    const char c = peek();
    if (c == '{') {
      v.kind_ = Value::Kind::object;
      ++pos_;
      if (peek() == '}') {
        ++pos_;
        return v;
      }
      for (;;) {
        if (peek() != '"') fail("expected a key string");
        std::string key = parse_string();
        expect_char(':');
        v.object_.emplace_back(std::move(key), parse_value(depth + 1));
        const char d = peek();
        ++pos_;
        if (d == '}') break;
        if (d != ',') fail("expected ',' or '}'");
      }
    } else if (c == '[') {
      v.kind_ = Value::Kind::array;
      ++pos_;
      if (peek() == ']') {
        ++pos_;
        return v;
      }
      for (;;) {
        v.array_.push_back(parse_value(depth + 1));
        const char d = peek();
        ++pos_;
        if (d == ']') break;
        if (d != ',') fail("expected ',' or ']'");
      }
    } else if (c == '"') {
      v.kind_ = Value::Kind::string;
      v.string_ = parse_string();
    } else if (c == 't') {
      expect_word("true");
      v.kind_ = Value::Kind::boolean;
      v.boolean_ = true;
    } else if (c == 'f') {
      expect_word("false");
      v.kind_ = Value::Kind::boolean;
    } else if (c == 'n') {
      expect_word("null");
    } else {
      v.kind_ = Value::Kind::number;
      v.number_ = parse_number();
    }
    return v;
  }

  std::string parse_string() {
    expect_char('"');
    std::string out;
    for (;;) {
      if (pos_ >= s_.size()) fail("unterminated string");
      const char c = s_[pos_++];
      if (c == '"') break;
      if (static_cast<unsigned char>(c) < 0x20) fail("control character in string");
      if (c != '\\') {
        out.push_back(c);
        continue;
      }
      if (pos_ >= s_.size()) fail("unterminated escape");
      const char e = s_[pos_++];
      switch (e) {
        case '"': out.push_back('"'); break;
        case '\\': out.push_back('\\'); break;
        case '/': out.push_back('/'); break;
        case 'b': out.push_back('\b'); break;
        case 'f': out.push_back('\f'); break;
        case 'n': out.push_back('\n'); break;
        case 'r': out.push_back('\r'); break;
        case 't': out.push_back('\t'); break;
        case 'u': {
          if (pos_ + 4 > s_.size()) fail("short \\u escape");
          unsigned cp = 0;
          for (int i = 0; i < 4; ++i) {
            const char h = s_[pos_++];
            cp <<= 4;
            if (h >= '0' && h <= '9') cp |= static_cast<unsigned>(h - '0');
            else if (h >= 'a' && h <= 'f') cp |= static_cast<unsigned>(h - 'a' + 10);
            else if (h >= 'A' && h <= 'F') cp |= static_cast<unsigned>(h - 'A' + 10);
            else fail("bad \\u escape");
          }
          // UTF-8 encode (surrogate pairs are not needed by the reference files).
          if (cp < 0x80) {
            out.push_back(static_cast<char>(cp));
          } else if (cp < 0x800) {
            out.push_back(static_cast<char>(0xC0 | (cp >> 6)));
            out.push_back(static_cast<char>(0x80 | (cp & 0x3F)));
          } else {
            out.push_back(static_cast<char>(0xE0 | (cp >> 12)));
            out.push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
            out.push_back(static_cast<char>(0x80 | (cp & 0x3F)));
          }
          break;
        }
        default: fail("bad escape");
      }
    }
    return out;
  }

  // The RFC 8259 number grammar, checked strictly, then strtod (correctly rounded in glibc).
  double parse_number() {
    const std::size_t start = pos_;
    auto digit = [&] { return pos_ < s_.size() && s_[pos_] >= '0' && s_[pos_] <= '9'; };
    if (pos_ < s_.size() && s_[pos_] == '-') ++pos_;
    if (!digit()) fail("bad number");
    if (s_[pos_] == '0') {
      ++pos_;
    } else {
      while (digit()) ++pos_;
    }
    if (pos_ < s_.size() && s_[pos_] == '.') {
      ++pos_;
      if (!digit()) fail("bad fraction");
      while (digit()) ++pos_;
    }
    if (pos_ < s_.size() && (s_[pos_] == 'e' || s_[pos_] == 'E')) {
      ++pos_;
      if (pos_ < s_.size() && (s_[pos_] == '+' || s_[pos_] == '-')) ++pos_;
      if (!digit()) fail("bad exponent");
      while (digit()) ++pos_;
    }
    const std::string token = s_.substr(start, pos_ - start);
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(token.c_str(), &end);
    if (end != token.c_str() + token.size()) fail("bad number");
    // ERANGE on underflow still gives the correctly rounded subnormal or zero; on overflow
    // strtod returns +-HUGE_VAL, which a reference file never contains as a number.
    if (errno == ERANGE && (v == HUGE_VAL || v == -HUGE_VAL)) fail("number out of range");
    return v;
  }

  const std::string& s_;
  std::size_t pos_ = 0;
};

inline Value parse(const std::string& text) { return Parser(text).parse_document(); }

inline Value parse_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("json: cannot open " + path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse(ss.str());
}

} // namespace json
} // namespace microkf_test
