// Checking that text is UTF-8 before it reaches JSON (an instruction, an LLM's output, a safetensors header),
// so a bad byte is named by its offset instead of surfacing as the JSON library's own exception. CLIP's
// tokenizer decodes its text with utf8proc instead (clip/unicode_text.hpp).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "victor/error.hpp"

namespace victor {

namespace detail {

// Length of the UTF-8 sequence starting at s[i], or 0 if it is invalid (overlong, surrogate, > U+10FFFF).
inline std::size_t utf8_sequence_length(std::string_view s, std::size_t i) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = b(i);
  if (c < 0x80) return 1;
  std::size_t n;
  std::uint32_t cp;
  if ((c & 0xE0) == 0xC0) n = 2, cp = c & 0x1F;
  else if ((c & 0xF0) == 0xE0) n = 3, cp = c & 0x0F;
  else if ((c & 0xF8) == 0xF0) n = 4, cp = c & 0x07;
  else return 0;
  if (i + n > s.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    if ((b(i + k) & 0xC0) != 0x80) return 0;
    cp = (cp << 6) | (b(i + k) & 0x3F);
  }
  static constexpr std::uint32_t min_for_length[] = {0, 0, 0x80, 0x800, 0x10000};
  if (cp < min_for_length[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return 0;
  return n;
}

}  // namespace detail

// Throws parse_error naming the byte offset of the first invalid UTF-8 sequence.
inline void require_utf8(std::string_view s, std::string_view what) {
  for (std::size_t i = 0; i < s.size();) {
    const std::size_t n = detail::utf8_sequence_length(s, i);
    if (n == 0) throw parse_error(std::string(what) + ": invalid UTF-8 at byte " + std::to_string(i));
    i += n;
  }
}

}  // namespace victor
