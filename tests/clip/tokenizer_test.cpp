// CLIP BPE tokenizer: BPE, cleaning and pre-tokenisation on a tiny vocabulary of the test's own; Unicode
// classes, lower-casing and html.unescape against Python 3.11; and, with the real vocabulary, ids equal to
// the OpenAI reference tokenizer (fixtures from scripts/fixtures_tokenizer.py).
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>
#include <zlib.h>

#include "victor/encoders/clip/tokenizer.hpp"

using victor::clip::Padding;
using victor::clip::Tokenizer;
namespace unicode = victor::clip::unicode;

namespace {

const std::string real_vocabulary = VICTOR_SHARED_DIR "/clip/bpe_simple_vocab_16e6.txt.gz";

nlohmann::json load_json(const std::string& path) {
  std::ifstream in(path);
  REQUIRE(in);
  return nlohmann::json::parse(in);
}

// Ranks 0..3 build "hello</w>" from its bytes; "aa" exercises left-to-right merging of equal symbols.
Tokenizer tiny() {
  return Tokenizer::from_merges({{"l", "l"}, {"h", "e"}, {"he", "ll"}, {"hell", "o</w>"}, {"a", "a"}, {"w", "o"}});
}

std::vector<std::string> token_strings(const Tokenizer& t, const std::vector<int>& ids) {
  std::vector<std::string> out;
  for (int id : ids) out.push_back(t.vocabulary().token(id));
  return out;
}

std::filesystem::path temp_file(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("victor_tok_" + std::to_string(::getpid()) + "_" + name);
}

void write_file(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
}

std::u32string u32(std::string_view s) { return unicode::decode_utf8(s); }

// Tokenizes the real vocabulary once for the tests that need it; null (with a warning) when it is absent.
const Tokenizer* real_tokenizer() {
  static const std::unique_ptr<Tokenizer> t = []() -> std::unique_ptr<Tokenizer> {
    if (!std::filesystem::exists(real_vocabulary)) return nullptr;
    return std::make_unique<Tokenizer>(Tokenizer::from_file(real_vocabulary));
  }();
  if (!t) WARN("skipped: the real CLIP vocabulary is absent at " << real_vocabulary);
  return t.get();
}

}  // namespace

TEST_CASE("BPE merges by rank, every occurrence left to right, with </w> ending each word", "[tokenizer]") {
  const Tokenizer t = tiny();
  CHECK(t.vocabulary().size() == 512 + 6 + 2);
  CHECK(t.start_id() == 518);
  CHECK(t.end_id() == 519);
  CHECK(token_strings(t, t.encode("hello")) == std::vector<std::string>{"hello</w>"});
  CHECK(token_strings(t, t.encode("hell")) == std::vector<std::string>{"he", "l", "l</w>"});
  CHECK(token_strings(t, t.encode("aaaa")) == std::vector<std::string>{"aa", "a", "a</w>"});
  CHECK(token_strings(t, t.encode("aaaaa")) == std::vector<std::string>{"aa", "aa", "a</w>"});
  CHECK(token_strings(t, t.encode("wow")) == std::vector<std::string>{"wo", "w</w>"});
  // Bytes outside the printable range go through the byte-to-unicode table (space is U+0120, NUL U+0100).
  CHECK(t.vocabulary().byte_id(0x00, false) == 188);
  CHECK(t.vocabulary().token(t.vocabulary().byte_id(0x00, false)) == "\u0100");
  CHECK(t.vocabulary().token(t.vocabulary().byte_id('!', false)) == "!");
  CHECK(t.vocabulary().token(t.vocabulary().byte_id(0xE9, true)) == "\u00E9</w>");
}

TEST_CASE("tokenize adds start and end, truncates keeping the end, pads with zeros", "[tokenizer]") {
  const Tokenizer t = tiny();
  const auto ids = t.tokenize("hello hello");
  REQUIRE(ids.size() == 77);
  CHECK(ids[0] == t.start_id());
  CHECK(ids[1] == 515);
  CHECK(ids[2] == 515);
  CHECK(ids[3] == t.end_id());
  CHECK(std::all_of(ids.begin() + 4, ids.end(), [](int v) { return v == 0; }));
  CHECK(t.tokenize("", 77, Padding::none) == std::vector<int>{t.start_id(), t.end_id()});
  std::string many;
  for (int i = 0; i < 100; ++i) many += "hello ";
  const auto cut = t.tokenize(many, 10);
  REQUIRE(cut.size() == 10);
  CHECK(cut.back() == t.end_id());
  CHECK(std::count(cut.begin(), cut.end(), 515) == 8);
  CHECK_THROWS_AS(t.tokenize("x", 1), victor::shape_error);
  // Into a caller's buffer (a batch row): the same ids, and the unpadded length back.
  std::vector<int> row(77, -1);
  CHECK(t.tokenize_into("hello hello", row) == 4);
  CHECK(row == ids);
}

TEST_CASE("cleaning: html.unescape twice, whitespace collapsed and stripped, Python lower-casing", "[tokenizer]") {
  CHECK(Tokenizer::clean("  A&amp;amp;B \t\n C\u00a0D\u3000 ") == U"a&b c d");
  CHECK(Tokenizer::clean("\u2028\x1c\u0085") == U"");
  CHECK(Tokenizer::clean("ΟΔΟΣ ΟΔΟΣ.") == U"οδος οδος.");  // final sigma before space and punctuation
  CHECK(Tokenizer::clean("ΣΑ") == U"σα");
  CHECK(Tokenizer::clean("AΣ'A") == U"aσ'a");  // the apostrophe is case-ignorable: a letter follows
  CHECK(Tokenizer::clean("İ") == U"i\u0307");
  CHECK(Tokenizer::clean("ǅ") == U"ǆ");
}

TEST_CASE("pre-tokenisation follows the reference pattern, leftmost first", "[tokenizer]") {
  auto pieces = [](std::string_view s) {
    const std::u32string text = Tokenizer::clean(s);
    std::vector<std::string> out;
    for (auto p : Tokenizer::pretokenize(text)) out.push_back(unicode::encode_utf8(p));
    return out;
  };
  using V = std::vector<std::string>;
  CHECK(pieces("don't") == V{"don", "'t"});
  CHECK(pieces("'sun") == V{"'s", "un"});
  CHECK(pieces("they'll've") == V{"they", "'ll", "'ve"});
  CHECK(pieces("x'y") == V{"x", "'", "y"});
  CHECK(pieces("2024!") == V{"2", "0", "2", "4", "!"});
  CHECK(pieces("a.b,,c") == V{"a", ".", "b", ",,", "c"});
  CHECK(pieces("<|endoftext|>x") == V{"<|endoftext|>", "x"});
  CHECK(pieces("<<|endoftext|>") == V{"<<|", "endoftext", "|>"});
  CHECK(pieces("'ſx") == V{"'ſ", "x"});  // IGNORECASE: long s folds to s
  CHECK(pieces("e\u0301") == V{"e", "\u0301"});  // a combining mark is neither letter nor number
  CHECK(pieces("日本語 ½") == V{"日本語", "½"});
}

TEST_CASE("invalid UTF-8 raises a parse_error with the byte offset", "[tokenizer][errors]") {
  const Tokenizer t = tiny();
  CHECK_THROWS_WITH(t.encode("ab\xFF" "cd"), Catch::Contains("byte offset 2"));
  CHECK_THROWS_AS(t.encode("\xC0\xAF"), victor::parse_error);            // overlong
  CHECK_THROWS_AS(t.encode("x\xED\xA0\x80"), victor::parse_error);       // surrogate
  CHECK_THROWS_WITH(t.encode("abc\xE2\x82"), Catch::Contains("byte offset 3"));  // truncated
  CHECK_THROWS_AS(t.decode(std::vector<int>{100000}), victor::schema_error);
  std::mt19937 rng(11);
  for (int trial = 0; trial < 3000; ++trial) {
    std::string s(1 + rng() % 24, '\0');
    for (auto& c : s) c = char(rng());
    try {
      const auto ids = t.tokenize(s);
      REQUIRE(ids.size() == 77);
      for (int id : ids) REQUIRE((id >= 0 && std::size_t(id) < t.vocabulary().size()));
    } catch (const victor::parse_error&) {
    }
  }
}

TEST_CASE("decode inverts encode up to the </w> spaces and replaces broken UTF-8 like Python", "[tokenizer]") {
  const Tokenizer t = tiny();
  CHECK(t.decode(t.encode("hello, wörld 😀")) == "hello , wörld 😀 ");
  // The first byte of 'é' alone (its lead byte), then 'a': one U+FFFD for the cut sequence.
  const std::vector<int> ids = {t.vocabulary().byte_id(0xC3, false), t.vocabulary().byte_id('a', true)};
  CHECK(t.decode(ids) == "\uFFFDa ");
}

TEST_CASE("Unicode classes and lower-casing equal Python 3.11's on every assigned code point", "[tokenizer][unicode]") {
  const auto data = load_json(VICTOR_FIXTURES_DIR "/clip/unicode_python.json");
  INFO(data["reference"].get<std::string>());
  auto in_ranges = [](const nlohmann::json& ranges) {
    std::vector<bool> v(0x110000, false);
    for (const auto& r : ranges)
      for (auto c = r[0].get<std::uint32_t>(); c <= r[1].get<std::uint32_t>(); ++c) v[c] = true;
    return v;
  };
  const auto assigned = in_ranges(data["assigned"]);
  const auto letter = in_ranges(data["letter"]);
  const auto number = in_ranges(data["number"]);
  std::vector<bool> space(0x110000, false);
  for (const auto& c : data["space"]) space[c.get<std::uint32_t>()] = true;
  std::size_t checked = 0, class_mismatches = 0, lower_mismatches = 0;
  std::string first_mismatch;
  for (char32_t c = 0; c < 0x110000; ++c) {
    if (!assigned[c]) continue;
    // Characters assigned in Python's Unicode 14 but reclassified in utf8proc's newer data would show here.
    const bool same_class = unicode::is_letter(c) == letter[c] && unicode::is_number(c) == number[c] &&
                            unicode::is_space(c) == space[c];
    const auto it = data["lower"].find(std::to_string(std::uint32_t(c)));
    const std::u32string expected = it == data["lower"].end() ? std::u32string(1, c) : u32(it->get<std::string>());
    const bool same_lower = unicode::python_lower(std::u32string(1, c)) == expected;
    class_mismatches += !same_class;
    lower_mismatches += !same_lower;
    if ((!same_class || !same_lower) && first_mismatch.empty()) first_mismatch = std::to_string(std::uint32_t(c));
    ++checked;
  }
  INFO("first mismatch at code point " << first_mismatch);
  CHECK(checked > 140000);
  CHECK(class_mismatches == 0);
  CHECK(lower_mismatches == 0);
}

TEST_CASE("html.unescape equals Python's on numeric references and the supported names", "[tokenizer][html]") {
  const auto data = load_json(VICTOR_FIXTURES_DIR "/clip/tokenizer_cases.json");
  for (const auto& c : data["html_unescape"]) {
    const auto text = c["text"].get<std::string>();
    INFO(text);
    const std::u32string once = victor::clip::html::unescape(u32(text));
    CHECK(unicode::encode_utf8(once) == c["once"].get<std::string>());
    CHECK(unicode::encode_utf8(victor::clip::html::unescape(once)) == c["twice"].get<std::string>());
  }
}

TEST_CASE("vocabulary files: missing, garbage, truncated and malformed raise clear errors", "[tokenizer][errors]") {
  CHECK_THROWS_AS(Tokenizer::from_file("/nonexistent/bpe.txt.gz"), victor::io_error);
  const auto path = temp_file("bad.txt.gz");
  write_file(path, std::string("\x1f\x8b\x08\x00garbage that is not deflate data", 37));
  CHECK_THROWS_AS(Tokenizer::from_file(path), victor::parse_error);
  write_file(path, "#version: 0.2\nh e\nl l\n");
  CHECK_THROWS_WITH(Tokenizer::from_file(path), Catch::Contains("2 merges") && Catch::Contains("48894"));
  write_file(path, "#version: 0.2\nh e\nl l x\n");
  CHECK_THROWS_WITH(Tokenizer::from_file(path), Catch::Contains("line 3") && Catch::Contains("3 symbols"));
  write_file(path, "#version\n\xFF\xFE bad\n");
  CHECK_THROWS_WITH(Tokenizer::from_file(path), Catch::Contains("not valid UTF-8"));
  if (std::filesystem::exists(real_vocabulary)) {
    std::ifstream in(real_vocabulary, std::ios::binary);
    std::string gz(200000, '\0');
    in.read(gz.data(), std::streamsize(gz.size()));
    write_file(path, gz);  // the first 200 kB of the gzip stream: cut inside the data
    CHECK_THROWS_AS(Tokenizer::from_file(path), victor::parse_error);
  }
  const auto vocab = temp_file("vocab.json"), merges = temp_file("merges.txt");
  write_file(vocab, "{not json");
  write_file(merges, "#version: 0.2\n");
  CHECK_THROWS_WITH(Tokenizer::from_hf_files(vocab, merges), Catch::Contains("not valid JSON"));
  write_file(vocab, R"({"a": "zero"})");
  CHECK_THROWS_WITH(Tokenizer::from_hf_files(vocab, merges), Catch::Contains("token 'a'"));
  std::filesystem::remove(path);
  std::filesystem::remove(vocab);
  std::filesystem::remove(merges);
}

TEST_CASE("the real vocabulary gives the OpenAI tokenizer's ids", "[tokenizer][real_vocabulary]") {
  const Tokenizer* t = real_tokenizer();
  if (!t) return;
  CHECK(t->vocabulary().size() == 49408);
  CHECK(t->start_id() == 49406);
  CHECK(t->end_id() == 49407);
  // The known cases of ../shared/clip/README.md.
  CHECK(t->tokenize("a photo of a cat", 77, Padding::none) == std::vector<int>{49406, 320, 1125, 539, 320, 2368, 49407});
  CHECK(t->tokenize("a photo of a dog", 77, Padding::none) == std::vector<int>{49406, 320, 1125, 539, 320, 1929, 49407});
  CHECK(t->tokenize("Hello, world!", 77, Padding::none) == std::vector<int>{49406, 3306, 267, 1002, 256, 49407});
  CHECK(t->tokenize("", 77, Padding::none) == std::vector<int>{49406, 49407});

  const auto data = load_json(VICTOR_FIXTURES_DIR "/clip/tokenizer_cases.json");
  REQUIRE(data["cases"].size() >= 60);
  for (const auto& c : data["cases"]) {
    const auto text = c["text"].get<std::string>();
    INFO(text);
    auto expected = c["ids"].get<std::vector<int>>();
    CHECK(t->tokenize(text, 77, Padding::none) == expected);
    expected.resize(77, 0);
    CHECK(t->tokenize(text) == expected);
  }
}

TEST_CASE("HuggingFace vocab.json + merges.txt give the same ids", "[tokenizer][real_vocabulary]") {
  const Tokenizer* t = real_tokenizer();
  if (!t) return;
  // Write the real vocabulary in HF's layout, then read it back through the HF loader.
  nlohmann::json vocab = nlohmann::json::object();
  for (std::size_t i = 0; i < t->vocabulary().size(); ++i) vocab[t->vocabulary().token(int(i))] = i;
  std::string merges = "#version: 0.2\n";
  {
    gzFile f = gzopen(real_vocabulary.c_str(), "rb");
    std::string text;
    char buf[1 << 16];
    int n;
    while ((n = gzread(f, buf, sizeof buf)) > 0) text.append(buf, std::size_t(n));
    gzclose(f);
    std::size_t pos = text.find('\n') + 1;
    for (std::size_t k = 0; k < victor::clip::clip_merge_count; ++k) {
      const std::size_t next = text.find('\n', pos);
      merges += text.substr(pos, next - pos) + "\n";
      pos = next + 1;
    }
  }
  const auto dir = temp_file("hf");
  std::filesystem::create_directories(dir);
  write_file(dir / "vocab.json", vocab.dump());
  write_file(dir / "merges.txt", merges);
  const Tokenizer hf = Tokenizer::from_file(dir);
  const auto data = load_json(VICTOR_FIXTURES_DIR "/clip/tokenizer_cases.json");
  for (const auto& c : data["cases"]) {
    const auto text = c["text"].get<std::string>();
    INFO(text);
    CHECK(hf.tokenize(text, 77, Padding::none) == c["ids"].get<std::vector<int>>());
  }
  std::filesystem::remove_all(dir);
}

TEST_CASE("encode is safe from several threads sharing the BPE cache", "[tokenizer]") {
  const Tokenizer t = tiny();
  const std::vector<std::string> texts = {"hello wow", "aaaa hello", "héllo wörld", "wow wow wow"};
  std::vector<std::vector<int>> serial;
  for (const auto& s : texts) serial.push_back(t.encode(s));
  std::atomic<int> mismatches{0};
  std::vector<std::thread> threads;
  for (int k = 0; k < 2; ++k)
    threads.emplace_back([&] {
      for (int round = 0; round < 500; ++round)
        for (std::size_t i = 0; i < texts.size(); ++i)
          if (t.encode(texts[i]) != serial[i]) ++mismatches;
    });
  for (auto& th : threads) th.join();
  CHECK(mismatches == 0);
}
