// Python's html.unescape() over code points: every numeric reference (&#NNN; &#xHHH;, with or without ';', with
// HTML5's replacements for invalid values) and a subset of the named ones (see `named_entities`).
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace victor::clip::html {

struct NamedEntity {
  std::string_view name;
  char32_t value;
  bool without_semicolon;  // HTML5's legacy names, recognised without the ';' and as the longest prefix
};

// All 106 legacy names (the Latin-1 ones, each also with ';') and 118 common ';'-only names (Greek letters,
// typographic quotes and dashes, arrows, maths). Python's table has 2231 names; a name outside this subset is
// left as text, where Python would replace it.
inline constexpr NamedEntity named_entities[] = {
    {"AElig", 0xC6, true}, {"AMP", 0x26, true}, {"Aacute", 0xC1, true}, {"Acirc", 0xC2, true},
    {"Agrave", 0xC0, true}, {"Alpha", 0x391, false}, {"Aring", 0xC5, true}, {"Atilde", 0xC3, true},
    {"Auml", 0xC4, true}, {"Beta", 0x392, false}, {"COPY", 0xA9, true}, {"Ccedil", 0xC7, true},
    {"Chi", 0x3A7, false}, {"Dagger", 0x2021, false}, {"Delta", 0x394, false}, {"ETH", 0xD0, true},
    {"Eacute", 0xC9, true}, {"Ecirc", 0xCA, true}, {"Egrave", 0xC8, true}, {"Epsilon", 0x395, false},
    {"Eta", 0x397, false}, {"Euml", 0xCB, true}, {"GT", 0x3E, true}, {"Gamma", 0x393, false},
    {"Iacute", 0xCD, true}, {"Icirc", 0xCE, true}, {"Igrave", 0xCC, true}, {"Iota", 0x399, false},
    {"Iuml", 0xCF, true}, {"Kappa", 0x39A, false}, {"LT", 0x3C, true}, {"Lambda", 0x39B, false},
    {"Mu", 0x39C, false}, {"Ntilde", 0xD1, true}, {"Nu", 0x39D, false}, {"OElig", 0x152, false},
    {"Oacute", 0xD3, true}, {"Ocirc", 0xD4, true}, {"Ograve", 0xD2, true}, {"Omega", 0x3A9, false},
    {"Omicron", 0x39F, false}, {"Oslash", 0xD8, true}, {"Otilde", 0xD5, true}, {"Ouml", 0xD6, true},
    {"Phi", 0x3A6, false}, {"Pi", 0x3A0, false}, {"Prime", 0x2033, false}, {"Psi", 0x3A8, false},
    {"QUOT", 0x22, true}, {"REG", 0xAE, true}, {"Rho", 0x3A1, false}, {"Scaron", 0x160, false},
    {"Sigma", 0x3A3, false}, {"THORN", 0xDE, true}, {"Tau", 0x3A4, false}, {"Theta", 0x398, false},
    {"Uacute", 0xDA, true}, {"Ucirc", 0xDB, true}, {"Ugrave", 0xD9, true}, {"Upsilon", 0x3A5, false},
    {"Uuml", 0xDC, true}, {"Xi", 0x39E, false}, {"Yacute", 0xDD, true}, {"Yuml", 0x178, false},
    {"Zeta", 0x396, false}, {"aacute", 0xE1, true}, {"acirc", 0xE2, true}, {"acute", 0xB4, true},
    {"aelig", 0xE6, true}, {"agrave", 0xE0, true}, {"alpha", 0x3B1, false}, {"amp", 0x26, true},
    {"and", 0x2227, false}, {"apos", 0x27, false}, {"aring", 0xE5, true}, {"asymp", 0x2248, false},
    {"atilde", 0xE3, true}, {"auml", 0xE4, true}, {"bdquo", 0x201E, false}, {"beta", 0x3B2, false},
    {"brvbar", 0xA6, true}, {"bull", 0x2022, false}, {"cap", 0x2229, false}, {"ccedil", 0xE7, true},
    {"cedil", 0xB8, true}, {"cent", 0xA2, true}, {"chi", 0x3C7, false}, {"circ", 0x2C6, false},
    {"clubs", 0x2663, false}, {"copy", 0xA9, true}, {"cup", 0x222A, false}, {"curren", 0xA4, true},
    {"dagger", 0x2020, false}, {"darr", 0x2193, false}, {"deg", 0xB0, true}, {"delta", 0x3B4, false},
    {"diams", 0x2666, false}, {"divide", 0xF7, true}, {"eacute", 0xE9, true}, {"ecirc", 0xEA, true},
    {"egrave", 0xE8, true}, {"emsp", 0x2003, false}, {"ensp", 0x2002, false}, {"epsilon", 0x3B5, false},
    {"equiv", 0x2261, false}, {"eta", 0x3B7, false}, {"eth", 0xF0, true}, {"euml", 0xEB, true},
    {"euro", 0x20AC, false}, {"fnof", 0x192, false}, {"frac12", 0xBD, true}, {"frac14", 0xBC, true},
    {"frac34", 0xBE, true}, {"frasl", 0x2044, false}, {"gamma", 0x3B3, false}, {"ge", 0x2265, false},
    {"gt", 0x3E, true}, {"harr", 0x2194, false}, {"hearts", 0x2665, false}, {"hellip", 0x2026, false},
    {"iacute", 0xED, true}, {"icirc", 0xEE, true}, {"iexcl", 0xA1, true}, {"igrave", 0xEC, true},
    {"infin", 0x221E, false}, {"iota", 0x3B9, false}, {"iquest", 0xBF, true}, {"isin", 0x2208, false},
    {"iuml", 0xEF, true}, {"kappa", 0x3BA, false}, {"lambda", 0x3BB, false}, {"laquo", 0xAB, true},
    {"larr", 0x2190, false}, {"ldquo", 0x201C, false}, {"le", 0x2264, false}, {"lowast", 0x2217, false},
    {"loz", 0x25CA, false}, {"lrm", 0x200E, false}, {"lsaquo", 0x2039, false}, {"lsquo", 0x2018, false},
    {"lt", 0x3C, true}, {"macr", 0xAF, true}, {"mdash", 0x2014, false}, {"micro", 0xB5, true},
    {"middot", 0xB7, true}, {"minus", 0x2212, false}, {"mu", 0x3BC, false}, {"nabla", 0x2207, false},
    {"nbsp", 0xA0, true}, {"ndash", 0x2013, false}, {"ne", 0x2260, false}, {"not", 0xAC, true},
    {"notin", 0x2209, false}, {"ntilde", 0xF1, true}, {"nu", 0x3BD, false}, {"oacute", 0xF3, true},
    {"ocirc", 0xF4, true}, {"oelig", 0x153, false}, {"ograve", 0xF2, true}, {"oline", 0x203E, false},
    {"omega", 0x3C9, false}, {"omicron", 0x3BF, false}, {"or", 0x2228, false}, {"ordf", 0xAA, true},
    {"ordm", 0xBA, true}, {"oslash", 0xF8, true}, {"otilde", 0xF5, true}, {"ouml", 0xF6, true},
    {"para", 0xB6, true}, {"part", 0x2202, false}, {"permil", 0x2030, false}, {"phi", 0x3C6, false},
    {"pi", 0x3C0, false}, {"piv", 0x3D6, false}, {"plusmn", 0xB1, true}, {"pound", 0xA3, true},
    {"prime", 0x2032, false}, {"prod", 0x220F, false}, {"psi", 0x3C8, false}, {"quot", 0x22, true},
    {"radic", 0x221A, false}, {"raquo", 0xBB, true}, {"rarr", 0x2192, false}, {"rdquo", 0x201D, false},
    {"reg", 0xAE, true}, {"rho", 0x3C1, false}, {"rlm", 0x200F, false}, {"rsaquo", 0x203A, false},
    {"rsquo", 0x2019, false}, {"sbquo", 0x201A, false}, {"scaron", 0x161, false}, {"sect", 0xA7, true},
    {"shy", 0xAD, true}, {"sigma", 0x3C3, false}, {"sigmaf", 0x3C2, false}, {"spades", 0x2660, false},
    {"sum", 0x2211, false}, {"sup1", 0xB9, true}, {"sup2", 0xB2, true}, {"sup3", 0xB3, true},
    {"szlig", 0xDF, true}, {"tau", 0x3C4, false}, {"theta", 0x3B8, false}, {"thetasym", 0x3D1, false},
    {"thinsp", 0x2009, false}, {"thorn", 0xFE, true}, {"tilde", 0x2DC, false}, {"times", 0xD7, true},
    {"trade", 0x2122, false}, {"uacute", 0xFA, true}, {"uarr", 0x2191, false}, {"ucirc", 0xFB, true},
    {"ugrave", 0xF9, true}, {"uml", 0xA8, true}, {"upsih", 0x3D2, false}, {"upsilon", 0x3C5, false},
    {"uuml", 0xFC, true}, {"xi", 0x3BE, false}, {"yacute", 0xFD, true}, {"yen", 0xA5, true}, {"yuml", 0xFF, true},
    {"zeta", 0x3B6, false}, {"zwj", 0x200D, false}, {"zwnj", 0x200C, false}
};

inline const NamedEntity* find_entity(std::u32string_view name) {
  if (name.empty() || name.size() > 8) return nullptr;
  std::string ascii;
  for (char32_t c : name) {
    if (c >= 0x80) return nullptr;
    ascii.push_back(char(c));
  }
  const auto* end = std::end(named_entities);
  const auto* it = std::lower_bound(std::begin(named_entities), end, ascii,
                                    [](const NamedEntity& e, const std::string& n) { return e.name < n; });
  return it != end && it->name == ascii ? it : nullptr;
}

// The HTML5 rule for a numeric reference's value, as Python applies it: C1 controls read as Windows-1252,
// NUL/surrogates/out of range become U+FFFD, other non-characters and controls vanish (returns false).
inline bool numeric_reference(std::uint64_t n, char32_t& out) {
  static constexpr std::array<char32_t, 32> windows_1252 = {
      0x20AC, 0x81,   0x201A, 0x192,  0x201E, 0x2026, 0x2020, 0x2021, 0x2C6,  0x2030, 0x160,
      0x2039, 0x152,  0x8D,   0x17D,  0x8F,   0x90,   0x2018, 0x2019, 0x201C, 0x201D, 0x2022,
      0x2013, 0x2014, 0x2DC,  0x2122, 0x161,  0x203A, 0x153,  0x9D,   0x17E,  0x178};
  if (n == 0) return out = 0xFFFD, true;
  if (n == 0x0D) return out = 0x0D, true;
  if (n >= 0x80 && n <= 0x9F) return out = windows_1252[n - 0x80], true;
  if ((n >= 0xD800 && n <= 0xDFFF) || n > 0x10FFFF) return out = 0xFFFD, true;
  const bool invalid = (n >= 0x1 && n <= 0x8) || n == 0xB || (n >= 0xE && n <= 0x1F) || n == 0x7F ||
                       (n >= 0xFDD0 && n <= 0xFDEF) || (n & 0xFFFE) == 0xFFFE;
  if (invalid) return false;
  out = char32_t(n);
  return true;
}

// Python's pattern &(#[0-9]+;?|#[xX][0-9a-fA-F]+;?|[^\t\n\f <&#;]{1,32};?), replaced left to right.
// Writes into `out` (replacing its contents; it must not alias `s`).
inline void unescape(std::u32string_view s, std::u32string& out) {
  out.clear();
  auto digit = [](char32_t c, int base) -> int {
    if (c >= '0' && c <= '9') return int(c - '0');
    if (base == 16 && c >= 'a' && c <= 'f') return int(c - 'a' + 10);
    if (base == 16 && c >= 'A' && c <= 'F') return int(c - 'A' + 10);
    return -1;
  };
  std::size_t i = 0;
  while (i < s.size()) {
    if (s[i] != U'&') {
      out.push_back(s[i++]);
      continue;
    }
    std::size_t j = i + 1;
    if (j < s.size() && s[j] == U'#') {
      int base = 10;
      ++j;
      if (j < s.size() && (s[j] == U'x' || s[j] == U'X')) base = 16, ++j;
      const std::size_t first_digit = j;
      std::uint64_t n = 0;
      while (j < s.size() && digit(s[j], base) >= 0) n = std::min<std::uint64_t>(n * base + digit(s[j++], base), 0x110000);
      if (j == first_digit) {  // "&#" or "&#x" without digits: no reference here
        out.push_back(s[i++]);
        continue;
      }
      if (j < s.size() && s[j] == U';') ++j;
      char32_t c;
      if (numeric_reference(n, c)) out.push_back(c);
      i = j;
      continue;
    }
    auto name_char = [](char32_t c) {
      return c != U'\t' && c != U'\n' && c != U'\f' && c != U' ' && c != U'<' && c != U'&' && c != U'#' && c != U';';
    };
    while (j < s.size() && j - (i + 1) < 32 && name_char(s[j])) ++j;
    if (j == i + 1) {
      out.push_back(s[i++]);
      continue;
    }
    const bool semicolon = j < s.size() && s[j] == U';';
    const std::u32string_view name = s.substr(i + 1, j - (i + 1));
    const std::size_t end = j + (semicolon ? 1 : 0);
    if (const NamedEntity* e = find_entity(name); e && (semicolon || e->without_semicolon)) {
      out.push_back(e->value);
      i = end;
      continue;
    }
    // Longest legacy name that prefixes the text (at least two characters), the rest kept as text.
    bool replaced = false;
    for (std::size_t len = name.size() + (semicolon ? 1 : 0) - 1; len >= 2 && !replaced; --len) {
      if (const NamedEntity* e = find_entity(name.substr(0, len)); e && e->without_semicolon) {
        out.push_back(e->value);
        out.append(s.substr(i + 1 + len, end - (i + 1 + len)));
        replaced = true;
      }
    }
    if (!replaced) out.append(s.substr(i, end - i));
    i = end;
  }
}

inline std::u32string unescape(std::u32string_view s) {
  std::u32string out;
  unescape(s, out);
  return out;
}

}  // namespace victor::clip::html
