// Unicode text as CLIP's Python tokenizer sees it: strict UTF-8 decoding, Python's str.isspace() and
// str.lower(), and the \p{L} / \p{N} classes, all from utf8proc's character database.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include <utf8proc.h>

#include "victor/error.hpp"

namespace victor::clip::unicode {

// Decodes UTF-8 into `out` (replacing its contents), rejecting what Python's bytes.decode("utf-8") rejects
// (overlong forms, surrogates, values past U+10FFFF, truncated sequences), with the offset of the first bad byte.
inline void decode_utf8(std::string_view s, std::u32string& out) {
  out.clear();
  const auto* p = reinterpret_cast<const utf8proc_uint8_t*>(s.data());
  std::size_t i = 0;
  while (i < s.size()) {
    utf8proc_int32_t cp = 0;
    const auto n = utf8proc_iterate(p + i, utf8proc_ssize_t(s.size() - i), &cp);
    if (n <= 0)
      throw parse_error("text is not valid UTF-8: bad byte 0x" + std::string(1, "0123456789abcdef"[p[i] >> 4]) +
                        std::string(1, "0123456789abcdef"[p[i] & 15]) + " at byte offset " + std::to_string(i));
    out.push_back(char32_t(cp));
    i += std::size_t(n);
  }
}

inline std::u32string decode_utf8(std::string_view s) {
  std::u32string out;
  decode_utf8(s, out);
  return out;
}

inline void append_utf8(std::string& out, char32_t c) {
  utf8proc_uint8_t buf[4];
  const auto n = utf8proc_encode_char(utf8proc_int32_t(c), buf);
  out.append(reinterpret_cast<const char*>(buf), std::size_t(n));
}

inline std::string encode_utf8(std::u32string_view s) {
  std::string out;
  out.reserve(s.size());
  for (char32_t c : s) append_utf8(out, c);
  return out;
}

inline utf8proc_category_t category(char32_t c) { return utf8proc_category(utf8proc_int32_t(c)); }

// \p{L}: Lu, Ll, Lt, Lm, Lo.
inline bool is_letter(char32_t c) {
  const auto k = category(c);
  return k >= UTF8PROC_CATEGORY_LU && k <= UTF8PROC_CATEGORY_LO;
}

// \p{N}: Nd, Nl, No.
inline bool is_number(char32_t c) {
  const auto k = category(c);
  return k >= UTF8PROC_CATEGORY_ND && k <= UTF8PROC_CATEGORY_NO;
}

// Python's str.isspace(): category Zs, or bidirectional class WS, B or S (which adds U+001C..U+001F and U+0085).
inline bool is_space(char32_t c) {
  if (category(c) == UTF8PROC_CATEGORY_ZS) return true;
  const auto bidi = utf8proc_get_property(utf8proc_int32_t(c))->bidi_class;
  return bidi == UTF8PROC_BIDI_CLASS_WS || bidi == UTF8PROC_BIDI_CLASS_B || bidi == UTF8PROC_BIDI_CLASS_S;
}

// Unicode's Cased property, approximated from utf8proc's data (it has no property flag): Lu, Ll, Lt, anything
// with a case mapping (circled letters, Roman numerals), and the Other_Lowercase/Other_Uppercase characters
// without one that are not modifier letters (those are case-ignorable, so final sigma never asks).
inline bool is_cased(char32_t c) {
  const auto k = category(c);
  if (k == UTF8PROC_CATEGORY_LU || k == UTF8PROC_CATEGORY_LL || k == UTF8PROC_CATEGORY_LT) return true;
  const auto cp = utf8proc_int32_t(c);
  if (utf8proc_tolower(cp) != cp || utf8proc_toupper(cp) != cp) return true;
  return c == U'\u00AA' || c == U'\u00BA' || (c >= 0x1F130 && c <= 0x1F149) || (c >= 0x1F150 && c <= 0x1F169) ||
         (c >= 0x1F170 && c <= 0x1F189);
}

// Unicode's Case_Ignorable property: marks, format characters, modifier letters and symbols, and the word-break
// MidLetter / MidNumLet / Single_Quote punctuation (listed, since utf8proc has no word-break data).
inline bool is_case_ignorable(char32_t c) {
  switch (category(c)) {
    case UTF8PROC_CATEGORY_MN:
    case UTF8PROC_CATEGORY_ME:
    case UTF8PROC_CATEGORY_CF:
    case UTF8PROC_CATEGORY_LM:
    case UTF8PROC_CATEGORY_SK:
      return true;
    default:
      break;
  }
  for (char32_t p : {U'\'', U'.', U':', U'\u00B7', U'\u0387', U'\u055F', U'\u05F4', U'\u2018', U'\u2019',
                     U'\u2024', U'\u2027', U'\uFE13', U'\uFE52', U'\uFE55', U'\uFF07', U'\uFF0E', U'\uFF1A'})
    if (c == p) return true;
  return false;
}

// Python's str.lower(): the simple lower-case mapping (utf8proc) plus the two places where Python differs
// from it: U+0130 lower-cases to "i" + U+0307 (SpecialCasing), and U+03A3 becomes final sigma U+03C2 when a
// cased letter precedes it and none follows (ignoring case-ignorable characters on both sides).
inline void python_lower(std::u32string_view s, std::u32string& out) {
  out.clear();
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char32_t c = s[i];
    if (c == U'\u0130') {
      out += U"i\u0307";
    } else if (c == U'\u03A3') {
      std::size_t j = i;
      while (j > 0 && is_case_ignorable(s[j - 1])) --j;
      bool final_sigma = j > 0 && is_cased(s[j - 1]);
      if (final_sigma) {
        std::size_t k = i + 1;
        while (k < s.size() && is_case_ignorable(s[k])) ++k;
        final_sigma = k == s.size() || !is_cased(s[k]);
      }
      out.push_back(final_sigma ? U'\u03C2' : U'\u03C3');
    } else {
      out.push_back(char32_t(utf8proc_tolower(utf8proc_int32_t(c))));
    }
  }
}

inline std::u32string python_lower(std::u32string_view s) {
  std::u32string out;
  python_lower(s, out);
  return out;
}

}  // namespace victor::clip::unicode
