// victor-clip, run as a process: JSON lines on stdout, `--` for any text, exit 1 for bad files or
// arguments and 2 for bad usage; embeddings equal the library's on a small checkpoint with the real vocabulary.
#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "model_fixtures.hpp"
#include "victor/encoders/clip.hpp"

using namespace victor;
using namespace victor::clip;
namespace fs = std::filesystem;

namespace {

struct Run {
  int status;
  std::vector<nlohmann::json> lines;
  std::string err;
};

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// A directory of this run's files, removed at exit.
struct ScratchDir {
  fs::path path = fs::temp_directory_path() / ("victor-clip-cli-" + std::to_string(::getpid()));
  ScratchDir() { fs::create_directories(path); }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

const fs::path& scratch_dir() {
  static const ScratchDir dir;
  return dir.path;
}

Run run(const std::vector<std::string>& args) {
  std::string cmd = quote(VICTOR_CLIP_CLI);
  for (const auto& a : args) cmd += " " + quote(a);
  const fs::path err = scratch_dir() / "stderr.txt";
  cmd += " 2>" + quote(err.string());
  FILE* p = ::popen(cmd.c_str(), "r");
  REQUIRE(p);
  std::string out;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  const int status = ::pclose(p);
  Run r{WIFEXITED(status) ? WEXITSTATUS(status) : -1, {}, {}};
  std::istringstream lines(out);
  for (std::string line; std::getline(lines, line);) r.lines.push_back(nlohmann::json::parse(line));
  std::ifstream e(err);
  r.err.assign(std::istreambuf_iterator<char>(e), {});
  return r;
}

const std::string vocab = std::string(VICTOR_SHARED_DIR) + "/clip/bpe_simple_vocab_16e6.txt.gz";

// A small checkpoint with the real vocabulary size (so real token ids embed), written once per run.
const std::string& small_weights() {
  static const std::string path = [] {
    Config c;
    c.vision = {64, 1, 1, 16, 32, 16};
    c.text = {64, 1, 1, 77, 49408, 16};
    const fs::path p = scratch_dir() / "small.safetensors";
    to_safetensors(synthetic_weights(c), Naming::huggingface).save(p);
    return p.string();
  }();
  return path;
}

const std::string& test_png() {
  static const std::string path = [] {
    Image im(41, 29);
    for (std::size_t i = 0; i < im.pixels.size(); ++i) im.pixels[i] = std::uint8_t(i * 13 % 256);
    const fs::path p = scratch_dir() / "frame.png";
    io::save_png(p, im.view());
    return p.string();
  }();
  return path;
}

Matrix json_row(const nlohmann::json& j) {
  const auto v = j.get<std::vector<float>>();
  return Eigen::Map<const Matrix>(v.data(), 1, Eigen::Index(v.size()));
}

}  // namespace

TEST_CASE("tokenize prints ids with start and end, and -- passes any text", "[clip][cli]") {
  if (!fs::exists(vocab)) {
    WARN("real CLIP vocabulary absent at " << vocab << ": skipped");
    return;
  }
  const Run r = run({"tokenize", "--vocab", vocab, "--", "a photo of a cat", "", "--not-an-option"});
  REQUIRE(r.status == 0);
  REQUIRE(r.lines.size() == 3);
  CHECK(r.lines[0]["text"] == "a photo of a cat");
  CHECK(r.lines[0]["ids"] == std::vector<int>{49406, 320, 1125, 539, 320, 2368, 49407});
  CHECK(r.lines[1]["ids"] == std::vector<int>{49406, 49407});
  CHECK(r.lines[2]["text"] == "--not-an-option");
}

TEST_CASE("bad usage exits 2 with the usage, bad files and arguments exit 1 with the reason", "[clip][cli]") {
  for (const auto& args : std::vector<std::vector<std::string>>{
           {}, {"frobnicate"}, {"tokenize", "x"}, {"tokenize", "--vocab"}, {"tokenize", "--bogus", "1", "x"},
           {"embed-image", "--weights", "w", "--threads", "zero", "a.png"}, {"preprocess", "a.png", "b.png", "--out", "x"}}) {
    const Run r = run(args);
    CHECK(r.status == 2);
    CHECK(r.err.find("usage:") != std::string::npos);
  }
  const Run missing_vocab = run({"tokenize", "--vocab", "/nonexistent/vocab.txt.gz", "x"});
  CHECK(missing_vocab.status == 1);
  CHECK(missing_vocab.err.find("/nonexistent/vocab.txt.gz") != std::string::npos);
  const Run bad_weights = run({"embed-image", "--weights", test_png(), test_png()});  // a PNG is no checkpoint
  CHECK(bad_weights.status == 1);
  CHECK(bad_weights.err.find("safetensors") != std::string::npos);
  const Run bad_image = run({"embed-image", "--weights", small_weights(), small_weights()});
  CHECK(bad_image.status == 1);
  CHECK(bad_image.lines.empty());
}

TEST_CASE("preprocess writes the normalised CHW floats the library computes", "[clip][cli]") {
  const fs::path out = scratch_dir() / "pixels.f32";
  const Run r = run({"preprocess", test_png(), "--out", out.string()});
  REQUIRE(r.status == 0);
  std::ifstream f(out, std::ios::binary);
  std::vector<float> got(3 * 224 * 224 + 1);
  f.read(reinterpret_cast<char*>(got.data()), std::streamsize(got.size() * sizeof(float)));
  REQUIRE(f.gcount() == std::streamsize(3 * 224 * 224 * sizeof(float)));
  got.pop_back();
  std::vector<float> expected(3 * 224 * 224);
  Preprocessor{}(io::load_image(test_png()).view(), expected);
  CHECK(got == expected);
}

TEST_CASE("embed-image, embed-text and similarity equal the library's numbers", "[clip][cli]") {
  if (!fs::exists(vocab)) {
    WARN("real CLIP vocabulary absent at " << vocab << ": skipped");
    return;
  }
  Model<> model(load_weights(small_weights()));
  const float scale = std::exp(model.logit_scale);
  const VisionEncoder<> vision(std::move(model.vision), false);
  const clip::TextEncoder<> text(std::move(model.text), Tokenizer::from_file(vocab), false);
  const Image frame = io::load_image(test_png());
  Matrix image_e, text_e;
  vision.encode(std::vector<ImageView>{frame.view()}, image_e);
  const std::vector<std::string> texts{"a photo of a cat", ""};
  text.encode(texts, text_e);

  const Run img = run({"embed-image", "--weights", small_weights(), test_png()});
  REQUIRE(img.status == 0);
  REQUIRE(img.lines.size() == 1);
  CHECK(img.lines[0]["image"] == test_png());
  CHECK(clip_fixtures::relative_error(json_row(img.lines[0]["embedding"]), image_e) <= 1e-6);
  CHECK(json_row(img.lines[0]["normalized"]).norm() == Approx(1.0f));

  const Run txt = run({"embed-text", "--weights", small_weights(), "--vocab", vocab, "--", texts[0], texts[1]});
  REQUIRE(txt.status == 0);
  REQUIRE(txt.lines.size() == 2);
  CHECK(txt.lines[1]["ids"] == std::vector<int>{49406, 49407});
  for (int i = 0; i < 2; ++i)
    CHECK(clip_fixtures::relative_error(json_row(txt.lines[std::size_t(i)]["embedding"]), text_e.row(i)) <= 1e-6);

  const Run sim = run({"similarity", "--weights", small_weights(), "--vocab", vocab, "--image", test_png(), test_png(),
                       "--text", "--", texts[0], texts[1]});
  REQUIRE(sim.status == 0);
  REQUIRE(sim.lines.size() == 2);
  normalize_rows(image_e);
  normalize_rows(text_e);
  const Matrix logits = scale * image_e * text_e.transpose();
  CHECK(clip_fixtures::relative_error(json_row(sim.lines[1]["logits"]), logits) <= 1e-5);
  CHECK(sim.lines[0]["texts"] == texts);
}
