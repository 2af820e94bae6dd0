// A forgiving JSON reader for what LLMs really emit (DESIGN ambiguity 7): a ```json fence with
// prose around it, // and /* */ comments, trailing or missing commas, single quotes, Python's
// True/False/None and duplicated keys. The result is checked strictly against a schema afterwards.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "victor/error.hpp"
#include "victor/utf8.hpp"

namespace victor {

class LenientJsonReader {
 public:
  static constexpr int max_depth = 64;

  // Parses the first JSON value of `text` (inside the first ```json fence when there is one).
  static nlohmann::ordered_json parse(std::string_view text) {
    require_utf8(text, "LLM output");
    LenientJsonReader r(text, extract(text));
    r.skip_space();
    if (r.pos_ >= r.end_) r.fail("no JSON value found");
    return r.value(0);
  }

 private:
  LenientJsonReader(std::string_view text, std::pair<std::size_t, std::size_t> range)
      : text_(text), pos_(range.first), end_(range.second) {}

  // The fenced block if any; otherwise everything from the first '{' or '['.
  static std::pair<std::size_t, std::size_t> extract(std::string_view text) {
    if (auto fence = text.find("```"); fence != std::string_view::npos) {
      std::size_t start = text.find('\n', fence);
      start = start == std::string_view::npos ? text.size() : start + 1;
      const std::size_t close = text.find("```", start);
      return {start, close == std::string_view::npos ? text.size() : close};
    }
    const std::size_t start = text.find_first_of("{[");
    return {start == std::string_view::npos ? text.size() : start, text.size()};
  }

  [[noreturn]] void fail(const std::string& what) const {
    std::size_t line = 1, column = 1;
    for (std::size_t i = 0; i < pos_ && i < text_.size(); ++i) {
      if (text_[i] == '\n') ++line, column = 1;
      else ++column;
    }
    throw parse_error("LLM output, line " + std::to_string(line) + " column " + std::to_string(column) + ": " + what);
  }

  char peek() const { return pos_ < end_ ? text_[pos_] : '\0'; }

  void skip_space() {
    while (pos_ < end_) {
      const char c = text_[pos_];
      if (c == ' ' || c == '\t' || c == '\n' || c == '\r') {
        ++pos_;
      } else if (text_.substr(pos_, 2) == "//") {
        while (pos_ < end_ && text_[pos_] != '\n') ++pos_;
      } else if (text_.substr(pos_, 2) == "/*") {
        const std::size_t close = text_.find("*/", pos_ + 2);
        if (close == std::string_view::npos || close >= end_) fail("unterminated /* comment");
        pos_ = close + 2;
      } else {
        return;
      }
    }
  }

  nlohmann::ordered_json value(int depth) {
    if (depth > max_depth) fail("nesting deeper than " + std::to_string(max_depth) + " levels");
    skip_space();
    const char c = peek();
    if (c == '{') return object(depth);
    if (c == '[') return array(depth);
    if (c == '"' || c == '\'') return string();
    if (c == '-' || (c >= '0' && c <= '9')) return number();
    for (auto [word, v] : {std::pair<std::string_view, nlohmann::ordered_json>{"true", true}, {"false", false},
                           {"null", nullptr}, {"True", true}, {"False", false}, {"None", nullptr}})
      if (text_.substr(pos_, word.size()) == word) {
        pos_ += word.size();
        return v;
      }
    fail(c ? std::string("expected a value, found '") + c + "'" : "expected a value, found the end of the text");
  }

  nlohmann::ordered_json object(int depth) {
    ++pos_;  // '{'
    nlohmann::ordered_json out = nlohmann::ordered_json::object();
    for (;;) {
      skip_space();
      if (peek() == '}') return ++pos_, out;
      if (peek() == ',') {  // stray or trailing comma
        ++pos_;
        continue;
      }
      if (peek() != '"' && peek() != '\'') fail("expected a quoted key or '}'");
      const std::string key = string();
      skip_space();
      if (peek() != ':') fail("expected ':' after key \"" + key + "\"");
      ++pos_;
      nlohmann::ordered_json v = value(depth + 1);
      // A duplicated key: objects are merged (later keys win), anything else is replaced.
      if (auto it = out.find(key); it != out.end() && it->is_object() && v.is_object()) it->update(v);
      else out[key] = std::move(v);
    }
  }

  nlohmann::ordered_json array(int depth) {
    ++pos_;  // '['
    nlohmann::ordered_json out = nlohmann::ordered_json::array();
    for (;;) {
      skip_space();
      if (peek() == ']') return ++pos_, out;
      if (peek() == ',') {
        ++pos_;
        continue;
      }
      if (pos_ >= end_) fail("unterminated list");
      out.push_back(value(depth + 1));
    }
  }

  std::string string() {
    const char quote = text_[pos_++];
    std::string out;
    while (pos_ < end_) {
      const char c = text_[pos_++];
      if (c == quote) return out;
      if (c == '\n') fail("line break inside a string");
      if (c != '\\') {
        out += c;
        continue;
      }
      if (pos_ >= end_) break;
      const char e = text_[pos_++];
      switch (e) {
        case 'n': out += '\n'; break;
        case 't': out += '\t'; break;
        case 'r': out += '\r'; break;
        case 'b': out += '\b'; break;
        case 'f': out += '\f'; break;
        case 'u': append_code_point(out, unicode_escape()); break;
        default: out += e;  // \" \\ \/ \' and anything else taken literally
      }
    }
    fail("unterminated string");
  }

  std::uint32_t hex4() {
    if (pos_ + 4 > end_) fail("truncated \\u escape");
    std::uint32_t v = 0;
    for (int k = 0; k < 4; ++k) {
      const char h = text_[pos_++];
      v <<= 4;
      if (h >= '0' && h <= '9') v |= std::uint32_t(h - '0');
      else if (h >= 'a' && h <= 'f') v |= std::uint32_t(h - 'a' + 10);
      else if (h >= 'A' && h <= 'F') v |= std::uint32_t(h - 'A' + 10);
      else fail("bad hex digit in \\u escape");
    }
    return v;
  }

  std::uint32_t unicode_escape() {
    const std::uint32_t hi = hex4();
    if (hi < 0xD800 || hi > 0xDFFF) return hi;
    if (hi > 0xDBFF || text_.substr(pos_, 2) != "\\u") fail("unpaired surrogate in \\u escape");
    pos_ += 2;
    const std::uint32_t lo = hex4();
    if (lo < 0xDC00 || lo > 0xDFFF) fail("unpaired surrogate in \\u escape");
    return 0x10000 + ((hi - 0xD800) << 10) + (lo - 0xDC00);
  }

  static void append_code_point(std::string& out, std::uint32_t cp) {
    if (cp < 0x80) {
      out += char(cp);
    } else if (cp < 0x800) {
      out += char(0xC0 | (cp >> 6));
      out += char(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
      out += char(0xE0 | (cp >> 12));
      out += char(0x80 | ((cp >> 6) & 0x3F));
      out += char(0x80 | (cp & 0x3F));
    } else {
      out += char(0xF0 | (cp >> 18));
      out += char(0x80 | ((cp >> 12) & 0x3F));
      out += char(0x80 | ((cp >> 6) & 0x3F));
      out += char(0x80 | (cp & 0x3F));
    }
  }

  nlohmann::ordered_json number() {
    const std::size_t start = pos_;
    if (peek() == '-') ++pos_;
    while (pos_ < end_ && std::string_view("0123456789.eE+-").find(text_[pos_]) != std::string_view::npos) ++pos_;
    try {
      return nlohmann::ordered_json::parse(text_.substr(start, pos_ - start));
    } catch (const nlohmann::json::exception&) {
      pos_ = start;
      fail("malformed number");
    }
  }

  std::string_view text_;
  std::size_t pos_;
  std::size_t end_;
};

}  // namespace victor
