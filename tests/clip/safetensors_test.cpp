// safetensors reader/writer: round trips, a file assembled byte by byte from the format's definition, and
// every rule of the format broken once, each expected to raise a victor::error naming the rule.
#include <catch2/catch.hpp>

#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "victor/io/safetensors.hpp"

namespace st = victor::safetensors;

namespace {

// Matches an exception whose what() contains every one of `parts`.
struct WhatContains : Catch::MatcherBase<std::exception> {
  std::vector<std::string> parts;
  explicit WhatContains(std::initializer_list<std::string> p) : parts(p) {}
  bool match(const std::exception& e) const override {
    const std::string what = e.what();
    return std::ranges::all_of(parts, [&](const std::string& p) { return what.find(p) != std::string::npos; });
  }
  std::string describe() const override {
    std::string s = "has a message containing";
    for (const auto& p : parts) s += " '" + p + "'";
    return s;
  }
};

// A file from a header text and data bytes: u64 LE length, the text, the data (the format, verbatim).
std::vector<std::uint8_t> assemble(const std::string& header, const std::vector<std::uint8_t>& data) {
  std::vector<std::uint8_t> out(8 + header.size() + data.size());
  const std::uint64_t n = header.size();
  for (int i = 0; i < 8; ++i) out[i] = std::uint8_t(n >> (8 * i));
  std::copy(header.begin(), header.end(), out.begin() + 8);
  std::copy(data.begin(), data.end(), out.begin() + 8 + std::ptrdiff_t(header.size()));
  return out;
}

std::vector<std::uint8_t> le16(std::initializer_list<std::uint16_t> v) {
  std::vector<std::uint8_t> out;
  for (auto x : v) out.insert(out.end(), {std::uint8_t(x & 0xFF), std::uint8_t(x >> 8)});
  return out;
}

std::vector<std::uint8_t> f32_bytes(std::initializer_list<float> v) {
  std::vector<std::uint8_t> out(v.size() * 4);
  std::memcpy(out.data(), std::data(v), out.size());
  return out;
}

// A header with one F32 tensor 'w' of `shape` at `offsets`, over `data_bytes` zero bytes.
std::vector<std::uint8_t> one_tensor(const std::string& dtype, const std::string& shape, const std::string& offsets,
                                     std::size_t data_bytes) {
  return assemble(R"({"w":{"dtype":")" + dtype + R"(","shape":)" + shape + R"(,"data_offsets":)" + offsets + "}}",
                  std::vector<std::uint8_t>(data_bytes, 0));
}

std::filesystem::path temp_path(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("victor_st_" + std::to_string(::getpid()) + "_" + name);
}

}  // namespace

TEST_CASE("writer and reader round-trip F32, F16 and BF16 with metadata", "[safetensors]") {
  victor::Matrix a(3, 4);
  for (int i = 0; i < a.size(); ++i) a.data()[i] = 0.25f * float(i) - 1.0f;  // exact in all three dtypes
  const std::vector<float> bias = {1.5f, -2.0f, 0.0f};
  const std::vector<float> conv(2 * 3 * 2 * 2, 0.5f);

  st::Writer w;
  w.add("z.weight", a);
  w.add("a.bias", bias, {3}, st::Dtype::F16);
  w.add("m.conv", conv, {2, 3, 2, 2}, st::Dtype::BF16);
  w.metadata("format", "pt");
  const auto path = temp_path("roundtrip.safetensors");
  w.save(path);

  const st::File f = st::open(path);
  CHECK(f.names() == std::vector<std::string>{"a.bias", "m.conv", "z.weight"});
  CHECK(f.metadata().at("format") == "pt");
  CHECK(f.info("a.bias").dtype == st::Dtype::F16);
  CHECK(f.info("m.conv").shape == std::vector<std::int64_t>{2, 3, 2, 2});
  CHECK(f.read("z.weight") == a);
  const victor::Matrix b = f.read("a.bias");
  REQUIRE(b.rows() == 1);
  REQUIRE(b.cols() == 3);
  CHECK(b(0, 0) == 1.5f);
  CHECK(b(0, 1) == -2.0f);
  const victor::Matrix c = f.read("m.conv", {2, 3, 2, 2});
  CHECK(c.rows() == 2);
  CHECK(c.cols() == 12);
  CHECK((c.array() == 0.5f).all());

  std::vector<float> flat(12);
  f.read_into("z.weight", flat, std::vector<std::int64_t>{3, 4});
  CHECK(flat[5] == a(1, 1));
  CHECK_THROWS_AS(f.read_into("z.weight", std::span<float>(flat.data(), 11)), victor::shape_error);
  CHECK_THROWS_MATCHES(f.read("z.weight", {4, 3}), victor::shape_error, WhatContains({"z.weight", "[4, 3]"}));
  CHECK_THROWS_MATCHES(f.info("nope"), victor::format_error, WhatContains({"nope", "no such tensor"}));
  std::filesystem::remove(path);
}

TEST_CASE("writer output is canonical: sorted, contiguous, 8-byte aligned, independent of insertion order",
          "[safetensors]") {
  const std::vector<float> x = {1, 2, 3}, y = {4};
  st::Writer w1, w2;
  w1.add("b", x, {3});
  w1.add("a", y, {1});
  w2.add("a", y, {1});
  w2.add("b", x, {3});
  const auto bytes = w1.to_bytes();
  CHECK(bytes == w2.to_bytes());
  std::uint64_t n = 0;
  std::memcpy(&n, bytes.data(), 8);
  CHECK((8 + n) % 8 == 0);
  const std::string header(bytes.begin() + 8, bytes.begin() + 8 + std::ptrdiff_t(n));
  CHECK(header.find(R"("a":)") < header.find(R"("b":)"));
  const st::File f = st::from_bytes(bytes);
  CHECK(f.info("a").begin == 0);
  CHECK(f.info("b").begin == 4);
  CHECK_THROWS_AS(w1.add("a", y, {1}), victor::schema_error);
  CHECK_THROWS_AS(w1.add("c", y, {2}), victor::shape_error);
  CHECK_THROWS_AS(w1.add("__metadata__", y, {1}), victor::schema_error);
}

TEST_CASE("a file assembled from the format definition: unaligned data, F16/BF16 bit patterns, skippable I64",
          "[safetensors]") {
  // Header of odd length, so every tensor sits at an unaligned address; trailing spaces are allowed padding.
  const std::string header =
      R"({"__metadata__":{"format":"pt"},"h":{"dtype":"F16","shape":[5],"data_offsets":[0,10]},)"
      R"("b":{"dtype":"BF16","shape":[2],"data_offsets":[10,14]},)"
      R"("position_ids":{"dtype":"I64","shape":[1,2],"data_offsets":[14,30]},)"
      R"("f":{"dtype":"F32","shape":[1,2],"data_offsets":[30,38]}}    )";
  REQUIRE(header.size() % 2 == 1);
  std::vector<std::uint8_t> data = le16({0x3C00, 0xC000, 0x7BFF, 0x0001, 0x3555});  // 1, -2, 65504, 2^-24, ~1/3
  const auto bf = le16({0x3F80, 0xC0A0});                                               // 1, -5
  data.insert(data.end(), bf.begin(), bf.end());
  for (std::uint64_t id : {std::uint64_t(0), std::uint64_t(1)})
    for (int i = 0; i < 8; ++i) data.push_back(std::uint8_t(id >> (8 * i)));
  const auto fb = f32_bytes({3.5f, -0.125f});
  data.insert(data.end(), fb.begin(), fb.end());

  const st::File f = st::from_bytes(assemble(header, data), "spec.safetensors");
  const victor::Matrix h = f.read("h");
  CHECK(h(0, 0) == 1.0f);
  CHECK(h(0, 1) == -2.0f);
  CHECK(h(0, 2) == 65504.0f);
  CHECK(h(0, 3) == std::ldexp(1.0f, -24));
  CHECK(h(0, 4) == Approx(1.0 / 3.0).epsilon(1e-3));
  const victor::Matrix b = f.read("b");
  CHECK(b(0, 0) == 1.0f);
  CHECK(b(0, 1) == -5.0f);
  const victor::Matrix m = f.read("f");
  CHECK(m(0, 0) == 3.5f);
  CHECK(m(0, 1) == -0.125f);
  // The I64 tensor is listed and its bytes reachable, but it is not fp32-readable.
  CHECK(f.contains("position_ids"));
  CHECK(f.info("position_ids").dtype == st::Dtype::I64);
  CHECK(f.bytes("position_ids").size() == 16);
  CHECK(f.bytes("position_ids")[8] == 1);
  CHECK_THROWS_MATCHES(f.read("position_ids"), victor::format_error, WhatContains({"position_ids", "I64"}));
  CHECK(f.metadata().at("format") == "pt");
}

TEST_CASE("F16 and BF16 conversions are exact and round to nearest even", "[safetensors]") {
  // Every finite half survives half -> float -> half.
  for (std::uint32_t h = 0; h < 0x10000; ++h) {
    if ((h & 0x7C00) == 0x7C00) continue;
    const float f = st::half_to_float(std::uint16_t(h));
    REQUIRE(st::float_to_half(f) == h);
  }
  CHECK(st::half_to_float(0x7C00) == std::numeric_limits<float>::infinity());
  CHECK(std::isnan(st::half_to_float(st::float_to_half(std::nanf("")))));
  CHECK(st::float_to_half(65519.0f) == 0x7BFF);
  CHECK(st::float_to_half(65520.0f) == 0x7C00);
  // Halfway cases: 1 + 2^-11 lies between 1 and 1 + 2^-10 and goes to the even (1).
  CHECK(st::float_to_half(1.0f + std::ldexp(1.0f, -11)) == 0x3C00);
  CHECK(st::float_to_half(1.0f + 3 * std::ldexp(1.0f, -11)) == 0x3C02);
#ifdef __FLT16_MAX__
  std::mt19937 rng(7);
  std::uniform_int_distribution<std::uint32_t> bits;
  for (int i = 0; i < 200000; ++i) {
    const float f = std::bit_cast<float>(bits(rng));
    if (!std::isfinite(f)) continue;
    const _Float16 ref = static_cast<_Float16>(f);
    REQUIRE(st::float_to_half(f) == std::bit_cast<std::uint16_t>(ref));
  }
#endif
  CHECK(st::float_to_bf16(1.0f) == 0x3F80);
  CHECK(st::float_to_bf16(std::bit_cast<float>(0x3F808000u)) == 0x3F80);  // tie, to even
  CHECK(st::float_to_bf16(std::bit_cast<float>(0x3F818000u)) == 0x3F82);  // tie, to even
  CHECK(st::float_to_bf16(std::bit_cast<float>(0x3F808001u)) == 0x3F81);
}

TEST_CASE("every broken rule raises a format_error that names it", "[safetensors][errors]") {
  auto rejects = [](const std::vector<std::uint8_t>& bytes, const std::string& what) {
    CHECK_THROWS_MATCHES(st::from_bytes(bytes, "bad.safetensors"), victor::format_error,
                         WhatContains({"bad.safetensors", what}));
  };
  rejects({1, 2, 3}, "shorter than the 8-byte header size");
  rejects({0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x7F, '{', '}'}, "exceeds the limit");
  {
    auto huge = assemble("{}", {});
    const std::uint64_t n = 100'000'001;
    std::memcpy(huge.data(), &n, 8);
    rejects(huge, "exceeds the limit");
  }
  {
    auto cut = assemble(R"({"w":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}})", {0, 0, 0, 0});
    cut.resize(20);
    rejects(cut, "runs past the end of the file");
  }
  rejects(assemble("[1,2]", {}), "does not start with '{'");
  rejects(assemble("{not json}", {}), "not valid JSON");
  rejects(assemble("{\"a\":1", {}), "not valid JSON");
  rejects(assemble("{\"w\":5}", {}), "entry is not an object");
  rejects(assemble(R"({"w":{"dtype":"F32","shape":[1]}})", {}), "missing field 'data_offsets'");
  rejects(one_tensor("F33", "[1]", "[0,4]", 4), "unknown dtype 'F33'");
  rejects(one_tensor("F32", "[-1]", "[0,4]", 4), "not a non-negative integer");
  rejects(one_tensor("F32", "[1.5]", "[0,4]", 4), "not a non-negative integer");
  rejects(one_tensor("F32", "3", "[0,12]", 12), "shape is not an array");
  rejects(one_tensor("F32", "[2,2]", "[0,12]", 12), "needs 16");
  rejects(one_tensor("F32", "[1]", "[4,0]", 4), "end before they begin");
  rejects(one_tensor("F32", "[1]", "[0]", 4), "not a pair");
  rejects(one_tensor("F32", "[4294967296,4294967296,4294967296]", "[0,4]", 4), "too many elements");
  rejects(one_tensor("F32", "[1]", "[4,8]", 8), "(gap)");
  rejects(one_tensor("F32", "[2]", "[0,8]", 4), "truncated");
  rejects(one_tensor("F32", "[1]", "[0,4]", 6), "trailing bytes");
  rejects(assemble(R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},)"
                   R"("b":{"dtype":"F32","shape":[1],"data_offsets":[4,8]}})",
                   std::vector<std::uint8_t>(8)),
          "(overlap)");
  rejects(assemble(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]},)"
                   R"("a":{"dtype":"F32","shape":[1],"data_offsets":[4,8]}})",
                   std::vector<std::uint8_t>(8)),
          "appears twice");
  rejects(assemble(R"({"__metadata__":{"k":1}})", {}), "not a string");
  rejects(assemble(R"({"__metadata__":[]})", {}), "not an object of strings");
  CHECK_THROWS_AS(st::open("/nonexistent/victor.safetensors"), victor::io_error);
}

TEST_CASE("non-finite weights are rejected unless allowed", "[safetensors][errors]") {
  const std::vector<float> v = {1.0f, std::numeric_limits<float>::quiet_NaN()};
  st::Writer w;
  w.add("w", v, {2});
  CHECK_THROWS_MATCHES(st::from_bytes(w.to_bytes()).read("w"), victor::shape_error,
                       WhatContains({"'w'", "element 1 is not finite"}));
  const victor::Matrix m = st::from_bytes(w.to_bytes(), "ok", {.allow_non_finite = true}).read("w");
  CHECK(std::isnan(m(0, 1)));
}

TEST_CASE("truncation at every length and random garbage never crash", "[safetensors][errors]") {
  st::Writer w;
  const std::vector<float> v = {1, 2, 3, 4, 5, 6};
  w.add("x", v, {2, 3});
  w.add("y", v, {6}, st::Dtype::F16);
  const auto good = w.to_bytes();
  for (std::size_t n = 0; n < good.size(); ++n) {
    const std::vector<std::uint8_t> cut(good.begin(), good.begin() + std::ptrdiff_t(n));
    REQUIRE_THROWS_AS(st::from_bytes(cut), victor::format_error);
  }
  std::mt19937 rng(42);
  for (int trial = 0; trial < 2000; ++trial) {
    auto bytes = good;
    const int flips = 1 + int(rng() % 4);
    for (int k = 0; k < flips; ++k) bytes[rng() % bytes.size()] = std::uint8_t(rng());
    try {
      const st::File f = st::from_bytes(bytes);
      for (const auto& name : f.names()) (void)f.read(name);
    } catch (const victor::error&) {
      // Any victor::error is a fine answer to a corrupted file; anything else (or a crash) fails the test.
    }
  }
}

TEST_CASE("the writer refuses names and metadata that are not UTF-8, which a JSON header cannot hold", "[safetensors][errors]") {
  const std::vector<float> v = {1.0f};
  st::Writer w;
  CHECK_THROWS_MATCHES(w.add("w\xff", v, {1}), victor::parse_error, WhatContains({"tensor name", "invalid UTF-8 at byte 1"}));
  CHECK_THROWS_MATCHES(w.metadata("k\xc0\xaf", "v"), victor::parse_error, WhatContains({"metadata key", "byte 1"}));
  CHECK_THROWS_MATCHES(w.metadata("note", "ok \xed\xa0\x80"), victor::parse_error,  // a UTF-16 surrogate
                       WhatContains({"metadata 'note'", "byte 3"}));
  // Nothing refused was kept: the file still holds only what was accepted.
  w.add("w", v, {1});
  w.metadata("note", "caf\xc3\xa9");
  const st::File f = st::from_bytes(w.to_bytes());
  CHECK(f.names() == std::vector<std::string>{"w"});
  CHECK(f.metadata().size() == 1);
  CHECK(f.metadata().at("note") == "caf\xc3\xa9");
}
