// victor-clip: the CLIP pieces from the command line, one JSON object per input per line on stdout.
// Exit 0 on success, 1 for a bad file or argument (reason on stderr), 2 for bad usage (usage on stderr).
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "victor/encoders/clip.hpp"

namespace {

using namespace victor;
using namespace victor::clip;

constexpr const char* usage_text = R"(usage:
  victor-clip tokenize --vocab FILE [--] TEXT...
  victor-clip preprocess IMAGE --out FILE
  victor-clip embed-image --weights FILE [OPTIONS] IMAGE...
  victor-clip embed-text --weights FILE --vocab FILE [OPTIONS] [--] TEXT...
  victor-clip similarity --weights FILE --vocab FILE [OPTIONS] --image IMAGE... --text [--] TEXT...
FILE for --vocab: bpe_simple_vocab_16e6.txt.gz, or a directory with HF's vocab.json and merges.txt.
FILE for --weights: a CLIP safetensors checkpoint (HuggingFace or OpenAI naming).
OPTIONS: --vision-heads N, --text-heads N (default width / 64), --threads N (default: all).
`--` ends the options: every later argument is a text (or image), even one that is empty or starts with "--".
preprocess writes 3x224x224 little-endian float32, CHW, normalised with CLIP's mean and std.
)";

struct UsageError {
  std::string message;
};

// The parsed command line: named options with one value, and the positional lists.
struct Arguments {
  std::string command;
  std::map<std::string, std::string> options;
  std::vector<std::string> positional, images, texts;

  std::optional<std::string> get(const std::string& name) const {
    const auto it = options.find(name);
    return it == options.end() ? std::nullopt : std::optional(it->second);
  }
  std::string require(const std::string& name) const {
    if (auto v = get(name)) return *v;
    throw UsageError{command + " needs --" + name};
  }
  int number(const std::string& name) const {
    const auto v = get(name);
    if (!v) return 0;
    try {
      std::size_t used = 0;
      const int n = std::stoi(*v, &used);
      if (used == v->size() && n > 0) return n;
    } catch (const std::exception&) {
    }
    throw UsageError{"--" + name + " wants a positive integer, got '" + *v + "'"};
  }
};

Arguments parse(int argc, char** argv) {
  if (argc < 2) throw UsageError{"no subcommand"};
  Arguments a;
  a.command = argv[1];
  const std::vector<std::string> valued = {"vocab", "weights", "out", "vision-heads", "text-heads", "threads"};
  std::vector<std::string>* list = &a.positional;  // where bare arguments go; --image / --text switch it
  bool options_ended = false;
  for (int i = 2; i < argc; ++i) {
    const std::string arg = argv[i];
    if (options_ended || arg.size() < 2 || arg.rfind("--", 0) != 0) {
      list->push_back(arg);
    } else if (arg == "--") {
      options_ended = true;
    } else if (a.command == "similarity" && (arg == "--image" || arg == "--text")) {
      list = arg == "--image" ? &a.images : &a.texts;
    } else if (std::find(valued.begin(), valued.end(), arg.substr(2)) != valued.end()) {
      if (i + 1 >= argc) throw UsageError{arg + " needs a value"};
      a.options[arg.substr(2)] = argv[++i];
    } else {
      throw UsageError{"unknown option " + arg};
    }
  }
  for (const char* name : {"vision-heads", "text-heads", "threads"}) a.number(name);  // usage errors first
  return a;
}

nlohmann::json row(const Matrix& m, Eigen::Index r) {
  return std::vector<float>(m.row(r).data(), m.row(r).data() + m.cols());
}

Model<> load_model(const Arguments& a) {
  const int threads = a.number("threads");
  return Model<>(load_weights(a.require("weights"), LoadOptions{a.number("vision-heads"), a.number("text-heads")}),
                 EigenGemm(threads));
}

std::vector<Image> load_images(const std::vector<std::string>& paths) {
  std::vector<Image> images;
  for (const auto& p : paths) images.push_back(io::load_image(p));
  return images;
}

std::vector<ImageView> views(const std::vector<Image>& images) {
  std::vector<ImageView> v;
  for (const auto& i : images) v.push_back(i.view());
  return v;
}

void print(const nlohmann::json& j) { std::cout << j.dump() << '\n'; }

void require_inputs(const std::vector<std::string>& inputs, const std::string& what, const Arguments& a) {
  if (inputs.empty()) throw UsageError{a.command + " needs at least one " + what};
}

int tokenize(const Arguments& a) {
  require_inputs(a.positional, "TEXT", a);
  const Tokenizer tokenizer = Tokenizer::from_file(a.require("vocab"));
  for (const auto& text : a.positional)
    print({{"text", text}, {"ids", tokenizer.tokenize(text, Tokenizer::default_context, Padding::none)}});
  return 0;
}

int preprocess(const Arguments& a) {
  if (a.positional.size() != 1) throw UsageError{"preprocess takes exactly one IMAGE"};
  const std::string out = a.require("out");
  const Preprocessor pre;
  std::vector<float> pixels(pre.output_size());
  pre(io::load_image(a.positional[0]).view(), pixels);
  std::ofstream f(out, std::ios::binary);
  f.write(reinterpret_cast<const char*>(pixels.data()), std::streamsize(pixels.size() * sizeof(float)));
  if (!f.flush()) throw io_error("cannot write '" + out + "'");
  print({{"image", a.positional[0]}, {"out", out}, {"shape", {3, pre.size, pre.size}}});
  return 0;
}

int embed_image(const Arguments& a) {
  require_inputs(a.positional, "IMAGE", a);
  const auto images = load_images(a.positional);
  const VisionEncoder<> encoder(load_model(a).vision, false);
  Matrix e;
  encoder.encode(views(images), e);
  Matrix n = e;
  normalize_rows(n);
  for (std::size_t i = 0; i < images.size(); ++i)
    print({{"image", a.positional[i]}, {"embedding", row(e, Eigen::Index(i))}, {"normalized", row(n, Eigen::Index(i))}});
  return 0;
}

int embed_text(const Arguments& a) {
  require_inputs(a.positional, "TEXT", a);
  Tokenizer tokenizer = Tokenizer::from_file(a.require("vocab"));
  const clip::TextEncoder<> encoder(load_model(a).text, std::move(tokenizer), false);
  Matrix e;
  encoder.encode(a.positional, e);
  Matrix n = e;
  normalize_rows(n);
  const std::size_t context = std::size_t(encoder.tower().config().context);
  for (std::size_t i = 0; i < a.positional.size(); ++i)
    print({{"text", a.positional[i]},
           {"ids", encoder.tokenizer().tokenize(a.positional[i], context, Padding::none)},
           {"embedding", row(e, Eigen::Index(i))},
           {"normalized", row(n, Eigen::Index(i))}});
  return 0;
}

int similarity(const Arguments& a) {
  if (!a.positional.empty()) throw UsageError{"similarity takes its inputs after --image and --text"};
  require_inputs(a.images, "--image IMAGE", a);
  require_inputs(a.texts, "--text TEXT", a);
  const auto images = load_images(a.images);
  Tokenizer tokenizer = Tokenizer::from_file(a.require("vocab"));
  Model<> model = load_model(a);
  const float logit_scale = model.logit_scale;
  const VisionEncoder<> vision(std::move(model.vision));
  const clip::TextEncoder<> text(std::move(model.text), std::move(tokenizer));
  Matrix image_e, text_e;
  vision.encode(views(images), image_e);
  text.encode(a.texts, text_e);
  const Matrix logits = std::exp(logit_scale) * image_e * text_e.transpose();  // rows already normalised
  for (std::size_t i = 0; i < images.size(); ++i)
    print({{"image", a.images[i]}, {"texts", a.texts}, {"logits", row(logits, Eigen::Index(i))}});
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Arguments a = parse(argc, argv);
    if (a.command == "tokenize") return tokenize(a);
    if (a.command == "preprocess") return preprocess(a);
    if (a.command == "embed-image") return embed_image(a);
    if (a.command == "embed-text") return embed_text(a);
    if (a.command == "similarity") return similarity(a);
    if (a.command == "--help" || a.command == "-h" || a.command == "help") {
      std::cout << usage_text;
      return 0;
    }
    throw UsageError{"unknown subcommand '" + a.command + "'"};
  } catch (const UsageError& e) {
    std::cerr << "victor-clip: " << e.message << "\n" << usage_text;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "victor-clip: " << e.what() << "\n";
    return 1;
  }
}
