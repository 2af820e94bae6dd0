// CLIP's byte-level BPE vocabulary: the byte-to-unicode table, token strings and ids, merge ranks, read from
// OpenAI's bpe_simple_vocab_16e6.txt.gz (zlib) or HuggingFace's vocab.json + merges.txt.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>
#include <zlib.h>

#include "victor/encoders/clip/unicode_text.hpp"
#include "victor/error.hpp"

namespace victor::clip {

// The reference keeps lines 1 .. 49152 - 256 - 2 of the merges file (line 0 is a version header).
inline constexpr std::size_t clip_merge_count = 49152 - 256 - 2;

// GPT-2's reversible map from bytes to printable code points: printable Latin-1 bytes map to themselves, the
// other 68 bytes to U+0100 onwards, in byte order.
inline const std::array<char32_t, 256>& byte_to_unicode() {
  static const std::array<char32_t, 256> table = [] {
    std::array<char32_t, 256> t{};
    char32_t next = 256;
    for (int b = 0; b < 256; ++b) {
      const bool printable = (b >= '!' && b <= '~') || (b >= 0xA1 && b <= 0xAC) || (b >= 0xAE && b <= 0xFF);
      t[std::size_t(b)] = printable ? char32_t(b) : next++;
    }
    return t;
  }();
  return table;
}

// The bytes in the reference's vocabulary order: the printable ones ascending, then the rest ascending.
inline std::array<std::uint8_t, 256> bytes_in_vocabulary_order() {
  std::array<std::uint8_t, 256> order{};
  std::size_t n = 0;
  for (int pass = 0; pass < 2; ++pass)
    for (int b = 0; b < 256; ++b)
      if ((byte_to_unicode()[std::size_t(b)] < 256) == (pass == 0)) order[n++] = std::uint8_t(b);
  return order;
}

// Token strings (UTF-8 of byte-encoded text) and ids, plus merge ranks keyed by the pair of ids.
class BpeVocabulary {
 public:
  struct Merge {
    int rank;
    int merged;
  };

  // The reference's construction: 256 byte symbols, the same with "</w>", one token per merge, then the
  // start and end tokens; a string listed twice keeps its last id (as Python's dict does).
  static BpeVocabulary from_merges(const std::vector<std::pair<std::string, std::string>>& merges) {
    std::vector<std::string> tokens;
    tokens.reserve(512 + merges.size() + 2);
    for (std::uint8_t b : bytes_in_vocabulary_order()) tokens.push_back(byte_symbol(b));
    for (std::size_t i = 0; i < 256; ++i) tokens.push_back(tokens[i] + "</w>");
    for (const auto& [a, b] : merges) tokens.push_back(a + b);
    tokens.emplace_back("<|startoftext|>");
    tokens.emplace_back("<|endoftext|>");
    std::unordered_map<std::string, int> ids;
    for (std::size_t i = 0; i < tokens.size(); ++i) ids.insert_or_assign(tokens[i], int(i));
    return BpeVocabulary(std::move(tokens), std::move(ids), merges, "<merges>");
  }

  // OpenAI's merges file, gzip-compressed or plain (zlib reads both).
  static BpeVocabulary from_openai_file(const std::filesystem::path& path) {
    const std::string text = read_gzip(path);
    return from_merges(parse_merges(text, path.string()));
  }

  // HuggingFace's vocab.json (token -> id) and merges.txt ("#version" header, then one merge per line).
  static BpeVocabulary from_hf_files(const std::filesystem::path& vocab_json, const std::filesystem::path& merges_txt) {
    const std::string label = vocab_json.string();
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(read_text(vocab_json));
    } catch (const nlohmann::json::exception& e) {
      throw parse_error("vocabulary '" + label + "': not valid JSON: " + e.what());
    }
    if (!j.is_object()) throw parse_error("vocabulary '" + label + "': expected an object of token -> id");
    std::unordered_map<std::string, int> ids;
    std::vector<std::string> tokens;
    for (const auto& [token, id] : j.items()) {
      if (!id.is_number_integer() || id.get<std::int64_t>() < 0 || id.get<std::int64_t>() > (1 << 24))
        throw parse_error("vocabulary '" + label + "': token '" + token + "' has id " + id.dump() +
                          ", expected an integer in [0, 2^24]");
      const auto i = id.get<std::size_t>();
      if (tokens.size() <= i) tokens.resize(i + 1);
      tokens[i] = token;
      ids[token] = int(i);
    }
    std::string merges_text = read_text(merges_txt);
    // HF strips the text before splitting it into lines.
    while (!merges_text.empty() && (merges_text.back() == '\n' || merges_text.back() == ' ' || merges_text.back() == '\r'))
      merges_text.pop_back();
    return BpeVocabulary(std::move(tokens), std::move(ids), parse_merges(merges_text, merges_txt.string()), label);
  }

  std::size_t size() const { return tokens_.size(); }
  const std::string& token(int id) const {
    if (id < 0 || std::size_t(id) >= tokens_.size() || tokens_[std::size_t(id)].empty())
      throw schema_error("token id " + std::to_string(id) + " is not in the vocabulary of " +
                         std::to_string(tokens_.size()));
    return tokens_[std::size_t(id)];
  }
  int start_id() const { return start_; }
  int end_id() const { return end_; }
  // The symbol of one byte, alone or as the last of a word ("</w>" appended).
  int byte_id(std::uint8_t b, bool end_of_word) const { return end_of_word ? byte_end_ids_[b] : byte_ids_[b]; }
  const Merge* merge(int a, int b) const {
    const auto it = merges_.find(pair_key(a, b));
    return it == merges_.end() ? nullptr : &it->second;
  }

 private:
  BpeVocabulary(std::vector<std::string> tokens, std::unordered_map<std::string, int> ids,
                const std::vector<std::pair<std::string, std::string>>& merges, const std::string& label)
      : tokens_(std::move(tokens)) {
    auto require = [&](const std::string& t) {
      const auto it = ids.find(t);
      if (it == ids.end()) throw parse_error("vocabulary '" + label + "': token '" + t + "' is missing");
      return it->second;
    };
    for (int b = 0; b < 256; ++b) {
      byte_ids_[std::size_t(b)] = require(byte_symbol(std::uint8_t(b)));
      byte_end_ids_[std::size_t(b)] = require(byte_symbol(std::uint8_t(b)) + "</w>");
    }
    start_ = require("<|startoftext|>");
    end_ = require("<|endoftext|>");
    // A pair whose parts or result are not tokens can never be formed; later duplicates take the later rank.
    for (std::size_t r = 0; r < merges.size(); ++r) {
      const auto a = ids.find(merges[r].first), b = ids.find(merges[r].second);
      const auto m = ids.find(merges[r].first + merges[r].second);
      if (a != ids.end() && b != ids.end() && m != ids.end())
        merges_.insert_or_assign(pair_key(a->second, b->second), Merge{int(r), m->second});
    }
  }

  static std::uint64_t pair_key(int a, int b) { return std::uint64_t(std::uint32_t(a)) << 32 | std::uint32_t(b); }

  static std::string byte_symbol(std::uint8_t b) {
    std::string s;
    unicode::append_utf8(s, byte_to_unicode()[b]);
    return s;
  }

  static std::string read_text(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw io_error("vocabulary '" + path.string() + "': cannot open");
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }

  static std::string read_gzip(const std::filesystem::path& path) {
    gzFile f = gzopen(path.c_str(), "rb");
    if (!f) throw io_error("vocabulary '" + path.string() + "': cannot open");
    std::string text;
    char buf[1 << 16];
    int n;
    while ((n = gzread(f, buf, sizeof buf)) > 0) {
      text.append(buf, std::size_t(n));
      if (text.size() > (std::size_t(1) << 28)) break;
    }
    int code = Z_OK;
    const std::string message = n < 0 ? gzerror(f, &code) : "";
    gzclose(f);
    if (n < 0) throw parse_error("vocabulary '" + path.string() + "': corrupt gzip data: " + message);
    if (text.size() > (std::size_t(1) << 28)) throw parse_error("vocabulary '" + path.string() + "': larger than 256 MB");
    return text;
  }

  // Lines 1 .. clip_merge_count, each two symbols separated by whitespace, as the reference slices them.
  static std::vector<std::pair<std::string, std::string>> parse_merges(std::string_view text, const std::string& label) {
    (void)unicode::decode_utf8(text);  // the reference decodes the file as strict UTF-8
    std::vector<std::pair<std::string, std::string>> merges;
    merges.reserve(clip_merge_count);
    std::size_t pos = text.find('\n');
    std::size_t line = 1;
    while (pos != std::string_view::npos && merges.size() < clip_merge_count) {
      const std::size_t start = pos + 1;
      pos = text.find('\n', start);
      const std::string_view l = text.substr(start, pos == std::string_view::npos ? text.size() - start : pos - start);
      if (l.empty() && pos == std::string_view::npos) break;  // the newline that ends the file
      std::vector<std::string_view> parts;
      std::size_t i = 0;
      while (i < l.size()) {
        while (i < l.size() && is_ascii_space(l[i])) ++i;
        const std::size_t b = i;
        while (i < l.size() && !is_ascii_space(l[i])) ++i;
        if (i > b) parts.push_back(l.substr(b, i - b));
      }
      if (parts.size() != 2)
        throw parse_error("vocabulary '" + label + "': line " + std::to_string(line + 1) + " has " +
                          std::to_string(parts.size()) + " symbols, expected a merge of two");
      merges.emplace_back(parts[0], parts[1]);
      ++line;
    }
    if (merges.size() != clip_merge_count)
      throw parse_error("vocabulary '" + label + "': " + std::to_string(merges.size()) + " merges, CLIP's has " +
                        std::to_string(clip_merge_count) + " (truncated file?)");
    return merges;
  }

  static bool is_ascii_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

  std::vector<std::string> tokens_;
  std::array<int, 256> byte_ids_{};
  std::array<int, 256> byte_end_ids_{};
  int start_ = 0;
  int end_ = 0;
  std::unordered_map<std::uint64_t, Merge> merges_;
};

}  // namespace victor::clip
