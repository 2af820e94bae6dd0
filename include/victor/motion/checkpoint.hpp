// Checkpoints of the learned components in safetensors: parameters under a prefix, and the architecture
// (encoder, heads, classifier and text-encoder settings) as JSON metadata so a file rebuilds its own model.
#pragma once

#include <string>
#include <type_traits>
#include <utility>

#include <nlohmann/json.hpp>

#include "victor/encoders/conv_encoder.hpp"
#include "victor/encoders/hash_text_encoder.hpp"
#include "victor/encoders/pixel_encoder.hpp"
#include "victor/io/safetensors.hpp"
#include "victor/motion/mpe_model.hpp"
#include "victor/nn/checkpoint.hpp"
#include "victor/stage/state_classifier.hpp"

namespace victor {

inline std::string activation_name(nn::Activation a) {
  switch (a) {
    case nn::Activation::relu: return "relu";
    case nn::Activation::tanh: return "tanh";
    case nn::Activation::gelu: return "gelu";
    case nn::Activation::identity: return "identity";
  }
  return "relu";
}

inline nlohmann::json to_json(const PixelEncoderConfig& c) {
  return {{"input", c.input}, {"hidden", c.hidden}, {"dim", c.dim}, {"activation", activation_name(c.activation)}};
}
inline nlohmann::json to_json(const ConvEncoderConfig& c) {
  return {{"input", c.input}, {"input_height", c.input_height}, {"channels", c.channels}, {"kernel", c.kernel},
          {"stride", c.stride}, {"pad", c.pad}, {"hidden", c.hidden}, {"dim", c.dim}, {"keypoints", c.keypoints}};
}
inline nlohmann::json to_json(const MpeHeadConfig& c) {
  return {{"hidden", c.hidden},
          {"activation", activation_name(c.activation)},
          {"context_lag", c.context_lag},
          {"progress_context", c.progress_context}};
}
inline nlohmann::json to_json(const StateClassifierConfig& c) {
  return {{"crop", c.crop}, {"margin", c.margin}, {"encoder_hidden", c.encoder_hidden}, {"features", c.features},
          {"relevance_hidden", c.relevance_hidden}, {"box_features", c.box_features}};
}
inline nlohmann::json to_json(const HashTextEncoder& t) {
  return {{"width", t.width}, {"scale", t.scale}, {"word_weight", t.word_weight}, {"bigram_weight", t.bigram_weight},
          {"sentence_weight", t.sentence_weight}, {"seed", t.seed}};
}

// Reads a JSON object stored in the metadata entry `key`; errors name the file and the key.
inline nlohmann::json metadata_json(const safetensors::File& f, const std::string& key) {
  const auto it = f.metadata().find(key);
  if (it == f.metadata().end()) throw format_error("checkpoint '" + f.label() + "': no metadata entry '" + key + "'");
  try {
    auto j = nlohmann::json::parse(it->second);
    if (!j.is_object()) throw format_error("not an object");
    return j;
  } catch (const std::exception& e) {
    throw format_error("checkpoint '" + f.label() + "': metadata '" + key + "' is not a JSON object: " + e.what());
  }
}

// Layer widths read from a file must be plausible before anything is allocated from them.
inline void check_widths(const safetensors::File& f, const std::string& key, const std::vector<int>& widths) {
  for (int w : widths)
    if (w <= 0 || w > 1 << 16)
      throw format_error("checkpoint '" + f.label() + "': metadata '" + key + "': layer width " + std::to_string(w) +
                         " is outside [1, 65536]");
}

template <class Config, class Fn>
Config config_from(const safetensors::File& f, const std::string& key, Fn&& fill) {
  const auto j = metadata_json(f, key);
  Config c;
  try {
    fill(j, c);
  } catch (const nlohmann::json::exception& e) {
    throw format_error("checkpoint '" + f.label() + "': metadata '" + key + "': " + e.what());
  } catch (const error& e) {
    throw format_error("checkpoint '" + f.label() + "': metadata '" + key + "': " + e.what());
  }
  return c;
}

// The encoders a checkpoint can rebuild, by the name stored in "<prefix>encoder_type".
inline std::string encoder_type(const PixelEncoderConfig&) { return "pixel"; }
inline std::string encoder_type(const ConvEncoderConfig&) { return "conv"; }

inline void check_input_size(const safetensors::File& f, const std::string& key, int input) {
  if (input <= 0 || input > 1024)
    throw format_error("checkpoint '" + f.label() + "': metadata '" + key + "': input size " + std::to_string(input) +
                       " is outside [1, 1024]");
}

inline void read_config(const safetensors::File& f, const std::string& key, PixelEncoderConfig& out) {
  out = config_from<PixelEncoderConfig>(f, key, [](const nlohmann::json& j, PixelEncoderConfig& c) {
    c.input = j.at("input");
    c.hidden = j.at("hidden").get<std::vector<int>>();
    c.dim = j.at("dim");
    c.activation = nn::parse_activation(j.at("activation").get<std::string>());
  });
  check_input_size(f, key, out.input);
  check_widths(f, key, out.hidden);
  check_widths(f, key, {out.dim});
}
inline void read_config(const safetensors::File& f, const std::string& key, ConvEncoderConfig& out) {
  out = config_from<ConvEncoderConfig>(f, key, [](const nlohmann::json& j, ConvEncoderConfig& c) {
    c.input = j.at("input");
    c.input_height = j.value("input_height", 0);  // absent in checkpoints from before it: square
    c.channels = j.at("channels").get<std::vector<int>>();
    c.kernel = j.at("kernel");
    c.stride = j.at("stride");
    c.pad = j.at("pad");
    c.hidden = j.at("hidden").get<std::vector<int>>();
    c.dim = j.at("dim");
    c.keypoints = j.value("keypoints", false);  // absent in checkpoints from before it: no keypoints
  });
  check_input_size(f, key, out.input);
  if (out.input_height != 0) check_input_size(f, key, out.input_height);
  check_widths(f, key, out.channels);
  check_widths(f, key, out.hidden);
  check_widths(f, key, {out.dim});
  if (out.kernel <= 0 || out.kernel > 15 || out.stride <= 0 || out.stride > 15 || out.pad < 0 || out.pad >= out.kernel)
    throw format_error("checkpoint '" + f.label() + "': metadata '" + key + "': implausible kernel/stride/padding");
}

inline MpeHeadConfig head_config(const safetensors::File& f, const std::string& key) {
  return config_from<MpeHeadConfig>(f, key, [](const nlohmann::json& j, MpeHeadConfig& c) {
    c.hidden = j.at("hidden").get<std::vector<int>>();
    c.activation = nn::parse_activation(j.at("activation").get<std::string>());
    c.context_lag = j.value("context_lag", 0);  // absent before motion contexts: the paper's single frame
    if (c.context_lag < 0 || c.context_lag > 1000)
      throw format_error("context lag " + std::to_string(c.context_lag) + " is outside [0, 1000]");
    c.progress_context = j.value("progress_context", true);  // absent before it: both heads saw the context
  });
}
inline StateClassifierConfig state_classifier_config(const safetensors::File& f, const std::string& key) {
  return config_from<StateClassifierConfig>(f, key, [](const nlohmann::json& j, StateClassifierConfig& c) {
    c.crop = j.at("crop");
    c.margin = j.at("margin");
    c.encoder_hidden = j.at("encoder_hidden").get<std::vector<int>>();
    c.features = j.at("features");
    c.relevance_hidden = j.at("relevance_hidden").get<std::vector<int>>();
    c.box_features = j.at("box_features");
  });
}
inline HashTextEncoder hash_text_encoder(const safetensors::File& f, const std::string& key) {
  return config_from<HashTextEncoder>(f, key, [](const nlohmann::json& j, HashTextEncoder& t) {
    t.width = j.at("width");
    t.scale = j.at("scale");
    t.word_weight = j.at("word_weight");
    t.bigram_weight = j.at("bigram_weight");
    t.sentence_weight = j.at("sentence_weight");
    t.seed = j.at("seed");
    if (t.width == 0 || t.width > 1 << 16) throw format_error("width " + std::to_string(t.width) + " is outside [1, 65536]");
  });
}

// The MPE: its encoder's type and architecture under "<prefix>encoder_type"/"<prefix>encoder", the heads under
// "<prefix>heads", the text width under "<prefix>text_dim", and the parameters under the prefix.
template <class E>
void write_mpe(safetensors::Writer& w, MotionProgressModel<E>& model, const std::string& prefix) {
  w.metadata(prefix + "encoder_type", encoder_type(model.encoder().config()));
  w.metadata(prefix + "encoder", to_json(model.encoder().config()).dump());
  w.metadata(prefix + "heads", to_json(model.head_config()).dump());
  w.metadata(prefix + "text_dim", std::to_string(model.text_dim()));
  nn::Parameters<float> params;
  model.collect(params);
  nn::write_parameters(w, params, prefix);
}

template <class E>
MotionProgressModel<E> read_mpe(const safetensors::File& f, const std::string& prefix) {
  std::remove_cvref_t<decltype(std::declval<E>().config())> enc;
  const std::string want = encoder_type(enc);
  const auto type = f.metadata().find(prefix + "encoder_type");
  if (type == f.metadata().end() || type->second != want)
    throw format_error("checkpoint '" + f.label() + "': metadata '" + prefix + "encoder_type' is " +
                       (type == f.metadata().end() ? std::string("missing") : "\"" + type->second + "\"") +
                       ", expected \"" + want + "\"");
  read_config(f, prefix + "encoder", enc);
  const auto heads = head_config(f, prefix + "heads");
  check_widths(f, prefix + "heads", heads.hidden);
  const auto it = f.metadata().find(prefix + "text_dim");
  if (it == f.metadata().end()) throw format_error("checkpoint '" + f.label() + "': no metadata entry '" + prefix + "text_dim'");
  int text_dim = 0;
  try {
    text_dim = std::stoi(it->second);
  } catch (const std::exception&) {
  }
  if (text_dim <= 0 || text_dim > 1 << 16)
    throw format_error("checkpoint '" + f.label() + "': metadata '" + prefix + "text_dim' is \"" + it->second +
                       "\", expected a positive width");
  nn::Rng rng(0);
  MotionProgressModel<E> model(E(enc, rng), std::size_t(text_dim), heads, rng);
  nn::Parameters<float> params;
  model.collect(params);
  nn::read_parameters(f, params, prefix);
  return model;
}

inline void write_state_classifier(safetensors::Writer& w, StateClassifier<float>& model, const std::string& prefix) {
  w.metadata(prefix + "config", to_json(model.config()).dump());
  nn::Parameters<float> params;
  model.collect(params);
  nn::write_parameters(w, params, prefix);
}

template <TextEncoder Text>
StateClassifier<float> read_state_classifier(const safetensors::File& f, const std::string& prefix, const Schema& schema,
                                             const Text& text) {
  const auto cfg = state_classifier_config(f, prefix + "config");
  if (cfg.crop <= 0 || cfg.crop > 512)
    throw format_error("checkpoint '" + f.label() + "': metadata '" + prefix + "config': crop size " +
                       std::to_string(cfg.crop) + " is outside [1, 512]");
  check_widths(f, prefix + "config", cfg.encoder_hidden);
  check_widths(f, prefix + "config", cfg.relevance_hidden);
  check_widths(f, prefix + "config", {cfg.features});
  nn::Rng rng(0);
  StateClassifier<float> model(schema, text, cfg, rng);
  nn::Parameters<float> params;
  model.collect(params);
  nn::read_parameters(f, params, prefix);
  return model;
}

}  // namespace victor
