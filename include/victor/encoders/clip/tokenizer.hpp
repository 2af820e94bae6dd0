// OpenAI CLIP's BPE tokenizer (clip/simple_tokenizer.py + clip.tokenize), exact: cleaning, pre-tokenisation,
// byte-level BPE, start/end tokens and the 77-token context.
//
// Cleaning follows the reference except for ftfy.fix_text, which is not applied: text that ftfy would change
// (mojibake, curly quotes, ligatures, full-width forms, non-NFC sequences, control characters) can tokenise
// differently. html.unescape is exact for numeric references and a named subset (html_unescape.hpp).
#pragma once

#include <filesystem>
#include <mutex>
#include <shared_mutex>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "victor/encoders/clip/bpe_vocabulary.hpp"
#include "victor/encoders/clip/html_unescape.hpp"
#include "victor/encoders/clip/unicode_text.hpp"

namespace victor::clip {

enum class Padding { to_context, none };

class Tokenizer {
 public:
  static constexpr std::size_t default_context = 77;

  explicit Tokenizer(BpeVocabulary vocabulary) : vocab_(std::move(vocabulary)) {}

  // OpenAI's bpe_simple_vocab_16e6.txt.gz, or a directory holding HuggingFace's vocab.json and merges.txt.
  static Tokenizer from_file(const std::filesystem::path& path) {
    if (std::filesystem::is_directory(path))
      return from_hf_files(path / "vocab.json", path / "merges.txt");
    return Tokenizer(BpeVocabulary::from_openai_file(path));
  }
  static Tokenizer from_hf_files(const std::filesystem::path& vocab_json, const std::filesystem::path& merges_txt) {
    return Tokenizer(BpeVocabulary::from_hf_files(vocab_json, merges_txt));
  }
  // A vocabulary built from a (small) merge list, with the reference's layout; start/end are its last two ids.
  static Tokenizer from_merges(const std::vector<std::pair<std::string, std::string>>& merges) {
    return Tokenizer(BpeVocabulary::from_merges(merges));
  }

  const BpeVocabulary& vocabulary() const { return vocab_; }
  int start_id() const { return vocab_.start_id(); }
  int end_id() const { return vocab_.end_id(); }

  // Buffers of one tokenisation; the thread_local one behind the public calls keeps steady-state tokenising of
  // already-seen words allocation-free.
  struct Workspace {
    std::u32string decoded, unescaped, cleaned;
    std::vector<std::u32string_view> pieces;
    std::string bytes;
    std::vector<int> word, ids;
  };

  // The reference's text clean-up: html.unescape twice, strip, collapse whitespace runs to one space, strip,
  // str.lower(). Throws parse_error on invalid UTF-8. The result is in w.cleaned.
  static void clean(std::string_view text, Workspace& w) {
    unicode::decode_utf8(text, w.decoded);
    html::unescape(w.decoded, w.unescaped);
    html::unescape(w.unescaped, w.decoded);
    std::u32string& collapsed = w.unescaped;
    collapsed.clear();
    for (char32_t c : w.decoded) {
      if (!unicode::is_space(c)) {
        collapsed.push_back(c);
      } else if (!collapsed.empty() && collapsed.back() != U' ') {
        collapsed.push_back(U' ');
      }
    }
    if (!collapsed.empty() && collapsed.back() == U' ') collapsed.pop_back();
    unicode::python_lower(collapsed, w.cleaned);
  }
  static std::u32string clean(std::string_view text) {
    Workspace w;
    clean(text, w);
    return w.cleaned;
  }

  // The reference pattern <\|startoftext\|>|<\|endoftext\|>|'s|'t|'re|'ve|'m|'ll|'d|[\p{L}]+|[\p{N}]|
  // [^\s\p{L}\p{N}]+ (IGNORECASE), matched leftmost-first over cleaned text: the pieces BPE sees.
  static void pretokenize(std::u32string_view text, std::vector<std::u32string_view>& out) {
    static constexpr std::u32string_view literals[] = {U"<|startoftext|>", U"<|endoftext|>", U"'s", U"'t", U"'re",
                                                       U"'ve", U"'m", U"'ll", U"'d"};
    out.clear();
    std::size_t i = 0;
    while (i < text.size()) {
      std::size_t len = 0;
      for (auto lit : literals)
        if (matches_literal(text.substr(i), lit)) {
          len = lit.size();
          break;
        }
      if (len == 0) {
        const char32_t c = text[i];
        std::size_t j = i + 1;
        if (unicode::is_letter(c)) {
          while (j < text.size() && unicode::is_letter(text[j])) ++j;
        } else if (!unicode::is_number(c)) {
          if (unicode::is_space(c)) {
            ++i;
            continue;
          }
          while (j < text.size() && !unicode::is_space(text[j]) && !unicode::is_letter(text[j]) &&
                 !unicode::is_number(text[j]))
            ++j;
        }
        len = j - i;
      }
      out.push_back(text.substr(i, len));
      i += len;
    }
  }
  static std::vector<std::u32string_view> pretokenize(std::u32string_view text) {
    std::vector<std::u32string_view> out;
    pretokenize(text, out);
    return out;
  }

  // Token ids of `text`, without start and end tokens, into w.ids.
  void encode(std::string_view text, Workspace& w) const {
    clean(text, w);
    pretokenize(w.cleaned, w.pieces);
    w.ids.clear();
    for (std::u32string_view piece : w.pieces) {
      if (piece == U"<|startoftext|>" || piece == U"<|endoftext|>") {  // the reference's pre-filled BPE cache
        w.ids.push_back(piece == U"<|startoftext|>" ? start_id() : end_id());
        continue;
      }
      w.bytes.clear();
      for (char32_t c : piece) unicode::append_utf8(w.bytes, c);
      bpe_cached(w);
    }
  }
  std::vector<int> encode(std::string_view text) const {
    thread_local Workspace w;
    encode(text, w);
    return w.ids;
  }

  // clip.tokenize(text, context = out.size(), truncate=True) into `out`: start, ids, end, zeros. Too long keeps
  // the first context-2 ids and puts the end token last. Returns the length without padding.
  std::size_t tokenize_into(std::string_view text, std::span<int> out) const {
    if (out.size() < 2) throw shape_error("tokenize: context " + std::to_string(out.size()) + " cannot hold start and end");
    thread_local Workspace w;
    encode(text, w);
    const std::size_t body = std::min(w.ids.size(), out.size() - 2);
    out[0] = start_id();
    std::copy_n(w.ids.begin(), body, out.begin() + 1);
    out[body + 1] = end_id();
    std::fill(out.begin() + std::ptrdiff_t(body + 2), out.end(), 0);
    return body + 2;
  }

  // tokenize_into as a vector of `context` ids, or without the padding.
  std::vector<int> tokenize(std::string_view text, std::size_t context = default_context,
                            Padding padding = Padding::to_context) const {
    std::vector<int> ids(context);
    const std::size_t n = tokenize_into(text, ids);
    if (padding == Padding::none) ids.resize(n);
    return ids;
  }

  // The reference's decode: token strings joined, mapped back to bytes, decoded as UTF-8 with U+FFFD for
  // invalid sequences, "</w>" replaced by a space.
  std::string decode(std::span<const int> ids) const {
    static const std::unordered_map<char32_t, std::uint8_t> to_byte = [] {
      std::unordered_map<char32_t, std::uint8_t> m;
      for (int b = 0; b < 256; ++b) m[byte_to_unicode()[std::size_t(b)]] = std::uint8_t(b);
      return m;
    }();
    std::string bytes;
    for (int id : ids)
      for (char32_t c : unicode::decode_utf8(vocab_.token(id))) {
        const auto it = to_byte.find(c);
        if (it == to_byte.end()) throw schema_error("decode: token " + std::to_string(id) + " is not byte-encoded");
        bytes.push_back(char(it->second));
      }
    std::string text = decode_utf8_replacing(bytes);
    std::string out;
    for (std::size_t i = 0; i < text.size();) {
      if (text.compare(i, 4, "</w>") == 0) {
        out.push_back(' ');
        i += 4;
      } else {
        out.push_back(text[i++]);
      }
    }
    return out;
  }

 private:
  // A literal of the pattern at the start of `s`, case-insensitively: the text is lower-case already, where
  // simple case folding only adds U+017F LONG S as an 's'.
  static bool matches_literal(std::u32string_view s, std::u32string_view lit) {
    if (s.size() < lit.size()) return false;
    for (std::size_t k = 0; k < lit.size(); ++k)
      if (s[k] != lit[k] && !(s[k] == U'\u017F' && lit[k] == U's')) return false;
    return true;
  }

  // Byte-level BPE of w.bytes, appended to w.ids: repeatedly merge every occurrence, left to right, of the
  // adjacent pair with the lowest merge rank.
  void bpe(Workspace& w) const {
    std::vector<int>& word = w.word;
    word.resize(w.bytes.size());
    for (std::size_t i = 0; i < w.bytes.size(); ++i)
      word[i] = vocab_.byte_id(std::uint8_t(w.bytes[i]), i + 1 == w.bytes.size());
    while (word.size() > 1) {
      const BpeVocabulary::Merge* best = nullptr;
      int first = 0, second = 0;
      for (std::size_t i = 0; i + 1 < word.size(); ++i) {
        const auto* m = vocab_.merge(word[i], word[i + 1]);
        if (m && (!best || m->rank < best->rank)) best = m, first = word[i], second = word[i + 1];
      }
      if (!best) break;
      std::size_t n = 0;
      for (std::size_t i = 0; i < word.size(); ++n) {
        if (i + 1 < word.size() && word[i] == first && word[i + 1] == second) {
          word[n] = best->merged;
          i += 2;
        } else {
          word[n] = word[i++];
        }
      }
      word.resize(n);
    }
    w.ids.insert(w.ids.end(), word.begin(), word.end());
  }

  // Shared across threads; bounded, so a stream of distinct words cannot grow it without limit.
  void bpe_cached(Workspace& w) const {
    {
      std::shared_lock lock(cache_.mutex);
      if (const auto it = cache_.words.find(w.bytes); it != cache_.words.end()) {
        w.ids.insert(w.ids.end(), it->second.begin(), it->second.end());
        return;
      }
    }
    const std::size_t before = w.ids.size();
    bpe(w);
    std::unique_lock lock(cache_.mutex);
    if (cache_.words.size() >= Cache::capacity) cache_.words.clear();
    cache_.words.emplace(w.bytes, std::vector<int>(w.ids.begin() + std::ptrdiff_t(before), w.ids.end()));
  }

  // Python's bytes.decode("utf-8", errors="replace"): one U+FFFD per maximal invalid subsequence.
  static std::string decode_utf8_replacing(std::string_view s) {
    std::string out;
    std::size_t i = 0;
    while (i < s.size()) {
      const auto b0 = std::uint8_t(s[i]);
      std::size_t need = 0;
      std::uint8_t lo = 0x80, hi = 0xBF;
      if (b0 < 0x80) {
        out.push_back(char(b0));
        ++i;
        continue;
      }
      if (b0 >= 0xC2 && b0 <= 0xDF) need = 1;
      else if (b0 >= 0xE0 && b0 <= 0xEF) need = 2, lo = b0 == 0xE0 ? 0xA0 : 0x80, hi = b0 == 0xED ? 0x9F : 0xBF;
      else if (b0 >= 0xF0 && b0 <= 0xF4) need = 3, lo = b0 == 0xF0 ? 0x90 : 0x80, hi = b0 == 0xF4 ? 0x8F : 0xBF;
      std::size_t j = i + 1;
      bool complete = need > 0;
      for (std::size_t k = 0; k < need; ++k, ++j) {
        const auto b = j < s.size() ? std::uint8_t(s[j]) : 0;
        const bool ok = j < s.size() && b >= (k == 0 ? lo : 0x80) && b <= (k == 0 ? hi : 0xBF);
        if (!ok) {
          complete = false;
          break;
        }
      }
      if (complete) {
        out.append(s.substr(i, j - i));
      } else {
        out += "\xEF\xBF\xBD";
      }
      i = j;
    }
    return out;
  }

  struct Cache {
    static constexpr std::size_t capacity = 1 << 16;
    Cache() = default;
    Cache(const Cache&) {}  // a copied tokenizer starts with an empty cache and its own lock
    Cache& operator=(const Cache&) { return *this; }
    mutable std::shared_mutex mutex;
    mutable std::unordered_map<std::string, std::vector<int>> words;
  };

  BpeVocabulary vocab_;
  Cache cache_;
};

}  // namespace victor::clip
