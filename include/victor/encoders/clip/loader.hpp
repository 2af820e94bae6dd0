// Loads CLIP weights from any tensor source (a safetensors file, the synthetic formula) in either naming:
// HuggingFace `openai/clip-vit-base-patch32` or OpenAI's original state dict. The architecture is read
// from the tensor shapes, so ViT-B/16 and ViT-L/14 checkpoints load too.
#pragma once

#include <cmath>
#include <concepts>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "victor/encoders/clip/config.hpp"
#include "victor/encoders/clip/weights.hpp"
#include "victor/error.hpp"
#include "victor/io/safetensors.hpp"

namespace victor::clip {

using Shape = std::vector<std::int64_t>;

// Where tensors come from: names, shapes, and fp32 values in row-major order.
template <class S>
concept TensorSource = requires(const S& s, const std::string& name, std::span<float> out) {
  { s.contains(name) } -> std::convertible_to<bool>;
  { s.shape(name) } -> std::convertible_to<Shape>;  // only called for names it contains
  s.read_into(name, out);                            // out.size() equals the shape's element count
  { s.label() } -> std::convertible_to<std::string>;
};

enum class Naming { huggingface, openai };

// A safetensors file as a tensor source.
class SafetensorsSource {
 public:
  explicit SafetensorsSource(safetensors::File file) : file_(std::move(file)) {}
  bool contains(const std::string& name) const { return file_.contains(name); }
  Shape shape(const std::string& name) const { return file_.info(name).shape; }
  void read_into(const std::string& name, std::span<float> out) const { file_.read_into(name, out); }
  std::string label() const { return file_.label(); }

 private:
  safetensors::File file_;
};

// One checkpoint tensor and where its values go. `transposed`: stored [in, out] (OpenAI's projections).
struct Binding {
  std::string name;
  Shape shape;
  float* destination;
  bool transposed = false;
};

namespace detail {

inline std::string shape_text(const Shape& s) {
  std::string t = "[";
  for (std::size_t i = 0; i < s.size(); ++i) t += (i ? ", " : "") + std::to_string(s[i]);
  return t + "]";
}

// The names a scheme uses for the parts of one block and of each tower.
struct BlockNames {
  std::string ln_1, ln_2, out_proj, fc, proj;
};

inline BlockNames block_names(Naming n, const std::string& prefix) {
  if (n == Naming::huggingface)
    return {prefix + "layer_norm1", prefix + "layer_norm2", prefix + "self_attn.out_proj", prefix + "mlp.fc1",
            prefix + "mlp.fc2"};
  return {prefix + "ln_1", prefix + "ln_2", prefix + "attn.out_proj", prefix + "mlp.c_fc", prefix + "mlp.c_proj"};
}

inline std::string block_prefix(Naming n, bool vision, int i) {
  const std::string tower = n == Naming::huggingface ? (vision ? "vision_model." : "text_model.") : (vision ? "visual." : "");
  return tower + (n == Naming::huggingface ? "encoder.layers." : "transformer.resblocks.") + std::to_string(i) + ".";
}

inline void bind_layer_norm(std::vector<Binding>& out, const std::string& name, LayerNorm& p) {
  out.push_back({name + ".weight", {p.weight.size()}, p.weight.data()});
  out.push_back({name + ".bias", {p.bias.size()}, p.bias.data()});
}

inline void bind_linear(std::vector<Binding>& out, const std::string& name, Linear<>& p) {
  out.push_back({name + ".weight", {p.weight.rows(), p.weight.cols()}, p.weight.data()});
  if (p.bias.size()) out.push_back({name + ".bias", {p.bias.size()}, p.bias.data()});
}

inline void bind_block(std::vector<Binding>& out, Naming n, const std::string& prefix, Block<>& b) {
  const BlockNames names = block_names(n, prefix);
  const Eigen::Index w = b.out_proj.weight.rows();
  bind_layer_norm(out, names.ln_1, b.ln_1);
  if (n == Naming::huggingface) {
    // q, k, v are consecutive row ranges of the stacked [3 width, width] projection.
    const char* parts[] = {"q_proj", "k_proj", "v_proj"};
    for (Eigen::Index i = 0; i < 3; ++i) {
      out.push_back({prefix + "self_attn." + parts[i] + ".weight", {w, w}, b.in_proj.weight.data() + i * w * w});
      out.push_back({prefix + "self_attn." + parts[i] + ".bias", {w}, b.in_proj.bias.data() + i * w});
    }
  } else {
    out.push_back({prefix + "attn.in_proj_weight", {3 * w, w}, b.in_proj.weight.data()});
    out.push_back({prefix + "attn.in_proj_bias", {3 * w}, b.in_proj.bias.data()});
  }
  bind_linear(out, names.out_proj, b.out_proj);
  bind_layer_norm(out, names.ln_2, b.ln_2);
  bind_linear(out, names.fc, b.fc);
  bind_linear(out, names.proj, b.proj);
}

inline void bind_projection(std::vector<Binding>& out, Naming n, const std::string& hf_name,
                            const std::string& openai_name, Linear<>& p) {
  if (n == Naming::huggingface)
    out.push_back({hf_name, {p.weight.rows(), p.weight.cols()}, p.weight.data()});
  else
    out.push_back({openai_name, {p.weight.cols(), p.weight.rows()}, p.weight.data(), true});
}

}  // namespace detail

// Every tensor of `w` (already sized for its config) under the names of scheme `n`.
inline std::vector<Binding> bindings(Naming n, Weights<>& w) {
  using namespace detail;
  std::vector<Binding> out;
  const bool hf = n == Naming::huggingface;
  VisionWeights<>& v = w.vision;
  const auto p = v.config.patch, vw = v.config.width;
  out.push_back({hf ? "vision_model.embeddings.patch_embedding.weight" : "visual.conv1.weight", {vw, 3, p, p},
                 v.patch_embedding.weight.data()});
  out.push_back({hf ? "vision_model.embeddings.class_embedding" : "visual.class_embedding", {vw},
                 v.class_embedding.data()});
  out.push_back({hf ? "vision_model.embeddings.position_embedding.weight" : "visual.positional_embedding",
                 {v.positions.rows(), vw}, v.positions.data()});
  bind_layer_norm(out, hf ? "vision_model.pre_layrnorm" : "visual.ln_pre", v.ln_pre);  // sic: HF's spelling
  for (int i = 0; i < v.config.layers; ++i) bind_block(out, n, block_prefix(n, true, i), v.blocks[std::size_t(i)]);
  bind_layer_norm(out, hf ? "vision_model.post_layernorm" : "visual.ln_post", v.ln_post);
  bind_projection(out, n, "visual_projection.weight", "visual.proj", v.projection);

  TextWeights<>& t = w.text;
  const auto tw = t.config.width;
  out.push_back({hf ? "text_model.embeddings.token_embedding.weight" : "token_embedding.weight",
                 {t.token_embedding.rows(), tw}, t.token_embedding.data()});
  out.push_back({hf ? "text_model.embeddings.position_embedding.weight" : "positional_embedding",
                 {t.positions.rows(), tw}, t.positions.data()});
  for (int i = 0; i < t.config.layers; ++i) bind_block(out, n, block_prefix(n, false, i), t.blocks[std::size_t(i)]);
  bind_layer_norm(out, hf ? "text_model.final_layer_norm" : "ln_final", t.ln_final);
  bind_projection(out, n, "text_projection.weight", "text_projection", t.projection);
  out.push_back({"logit_scale", {}, &w.logit_scale});
  return out;
}

// Head counts are not in the tensors: CLIP uses width / 64, HF's config.json may say otherwise.
struct LoadOptions {
  int vision_heads = 0;  // 0: width / 64
  int text_heads = 0;
};

namespace detail {

template <TensorSource S>
Shape require(const S& src, const std::string& name, std::size_t rank) {
  if (!src.contains(name))
    throw format_error("clip checkpoint '" + src.label() + "': missing tensor '" + name + "'");
  Shape s = src.shape(name);
  if (s.size() != rank)
    throw format_error("clip checkpoint '" + src.label() + "': tensor '" + name + "' has shape " + shape_text(s) +
                       ", expected " + std::to_string(rank) + " dimensions");
  return s;
}

template <TensorSource S>
int count_layers(const S& src, Naming n, bool vision) {
  const std::string probe = n == Naming::huggingface ? "layer_norm1.weight" : "ln_1.weight";
  int layers = 0;
  while (src.contains(block_prefix(n, vision, layers) + probe)) ++layers;
  if (layers == 0)
    throw format_error("clip checkpoint '" + src.label() + "': missing tensor '" + block_prefix(n, vision, 0) + probe +
                       "' (no transformer blocks)");
  return layers;
}

inline int heads_for(const std::string& label, const char* tower, int width, int requested) {
  if (requested > 0) return requested;
  if (width % 64 != 0)
    throw format_error("clip checkpoint '" + label + "': " + tower + " width " + std::to_string(width) +
                       " is not a multiple of 64; give the head count in LoadOptions");
  return width / 64;
}

}  // namespace detail

// Which scheme a source uses, from a tensor only that scheme has.
template <TensorSource S>
Naming detect_naming(const S& src) {
  if (src.contains("vision_model.embeddings.patch_embedding.weight")) return Naming::huggingface;
  if (src.contains("visual.conv1.weight")) return Naming::openai;
  throw format_error("clip checkpoint '" + src.label() +
                     "': neither 'vision_model.embeddings.patch_embedding.weight' (HuggingFace) nor "
                     "'visual.conv1.weight' (OpenAI) is present: not a CLIP checkpoint");
}

// The architecture, read from shapes: widths from the embeddings, patch from the conv, grid from the
// positions, layers by counting blocks, embed from the projections.
template <TensorSource S>
Config infer_config(const S& src, Naming n, const LoadOptions& options = {}) {
  using detail::require;
  const bool hf = n == Naming::huggingface;
  Config c;
  const Shape conv = require(src, hf ? "vision_model.embeddings.patch_embedding.weight" : "visual.conv1.weight", 4);
  c.vision.width = int(conv[0]);
  c.vision.patch = int(conv[2]);
  const Shape vpos =
      require(src, hf ? "vision_model.embeddings.position_embedding.weight" : "visual.positional_embedding", 2);
  const auto grid = std::int64_t(std::llround(std::sqrt(double(std::max<std::int64_t>(vpos[0] - 1, 0)))));
  if (grid * grid + 1 != vpos[0] || conv[1] != 3 || conv[2] != conv[3])
    throw format_error("clip checkpoint '" + src.label() + "': patch embedding " + detail::shape_text(conv) +
                       " and positions " + detail::shape_text(vpos) +
                       " do not describe square RGB patches on a square grid plus a class token");
  c.vision.image = int(grid * conv[2]);
  c.vision.layers = detail::count_layers(src, n, true);
  c.vision.heads = detail::heads_for(src.label(), "vision", c.vision.width, options.vision_heads);
  const Shape vproj = require(src, hf ? "visual_projection.weight" : "visual.proj", 2);
  c.vision.embed = int(hf ? vproj[0] : vproj[1]);

  const Shape tok = require(src, hf ? "text_model.embeddings.token_embedding.weight" : "token_embedding.weight", 2);
  c.text.vocab = int(tok[0]);
  c.text.width = int(tok[1]);
  const Shape tpos = require(src, hf ? "text_model.embeddings.position_embedding.weight" : "positional_embedding", 2);
  c.text.context = int(tpos[0]);
  c.text.layers = detail::count_layers(src, n, false);
  c.text.heads = detail::heads_for(src.label(), "text", c.text.width, options.text_heads);
  const Shape tproj = require(src, hf ? "text_projection.weight" : "text_projection", 2);
  c.text.embed = int(hf ? tproj[0] : tproj[1]);
  try {
    validate(c.vision);
    validate(c.text);
  } catch (const error& e) {
    throw format_error("clip checkpoint '" + src.label() + "': " + e.what());
  }
  return c;
}

// Reads every bound tensor, checking presence and shape first (the error names both shapes).
template <TensorSource S>
void read_bindings(const S& src, const std::vector<Binding>& bindings) {
  std::vector<float> transposed;
  for (const Binding& b : bindings) {
    if (!src.contains(b.name))
      throw format_error("clip checkpoint '" + src.label() + "': missing tensor '" + b.name + "' of shape " +
                         detail::shape_text(b.shape));
    const Shape s = src.shape(b.name);
    if (s != b.shape)
      throw format_error("clip checkpoint '" + src.label() + "': tensor '" + b.name + "' has shape " +
                         detail::shape_text(s) + ", expected " + detail::shape_text(b.shape));
    std::size_t n = 1;
    for (auto d : b.shape) n *= std::size_t(d);
    if (!b.transposed) {
      src.read_into(b.name, {b.destination, n});
      continue;
    }
    transposed.resize(n);
    src.read_into(b.name, transposed);
    const Eigen::Index rows = b.shape[0], cols = b.shape[1];
    Eigen::Map<Matrix>(b.destination, cols, rows) = Eigen::Map<const Matrix>(transposed.data(), rows, cols).transpose();
  }
}

template <TensorSource S>
Weights<> load_weights(const S& src, const LoadOptions& options = {}) {
  const Naming n = detect_naming(src);
  Weights<> w = zero_weights(infer_config(src, n, options));
  read_bindings(src, bindings(n, w));
  return w;
}

// The weights as a safetensors file in scheme `n` (e.g. to convert between namings or save a checkpoint).
inline safetensors::Writer to_safetensors(const Weights<>& w, Naming n) {
  safetensors::Writer out;
  // bindings() hands out write pointers; here they are only read.
  for (const Binding& b : bindings(n, const_cast<Weights<>&>(w))) {
    std::size_t count = 1;
    for (auto d : b.shape) count *= std::size_t(d);
    if (!b.transposed) {
      out.add(b.name, std::span<const float>(b.destination, count), b.shape);
      continue;
    }
    const Matrix stored = Eigen::Map<const Matrix>(b.destination, b.shape[1], b.shape[0]).transpose();
    out.add(b.name, std::span<const float>(stored.data(), count), b.shape);
  }
  return out;
}

// Loads a CLIP safetensors checkpoint (HF `model.safetensors` or an OpenAI state dict saved as safetensors).
inline Weights<> load_weights(const std::filesystem::path& path, const LoadOptions& options = {}) {
  return load_weights(SafetensorsSource(safetensors::open(path)), options);
}

}  // namespace victor::clip
