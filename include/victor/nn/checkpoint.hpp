// Saves and restores parameters and Adam state through safetensors, with errors that name the tensor.
#pragma once

#include <string>

#include "victor/error.hpp"
#include "victor/io/safetensors.hpp"
#include "victor/nn/adam.hpp"
#include "victor/nn/parameter.hpp"

namespace victor::nn {

inline void write_parameters(safetensors::Writer& w, const Parameters<float>& params, const std::string& prefix = "") {
  for (const auto& p : params)
    w.add(prefix + p.name, std::span<const float>(p.value->data(), std::size_t(p.value->size())), p.shape);
}

// Reads every parameter by name; a missing tensor or a different shape throws, naming it.
inline void read_parameters(const safetensors::File& f, const Parameters<float>& params, const std::string& prefix = "") {
  for (const auto& p : params) {
    const std::string name = prefix + p.name;
    if (!f.contains(name))
      throw format_error("checkpoint '" + f.label() + "': missing tensor '" + name + "' of shape " +
                         safetensors::detail::shape_string(p.shape));
    f.read_into(name, std::span<float>(p.value->data(), std::size_t(p.value->size())), p.shape);
  }
}

// Adam moments as "<prefix>m.<name>" / "<prefix>v.<name>" and the step count in the metadata.
inline void write_adam_state(safetensors::Writer& w, const Parameters<float>& params, const AdamState<float>& s,
                             const std::string& prefix = "adam.") {
  for (std::size_t i = 0; i < params.size(); ++i) {
    w.add(prefix + "m." + params[i].name, std::span<const float>(s.m[i].data(), std::size_t(s.m[i].size())), params[i].shape);
    w.add(prefix + "v." + params[i].name, std::span<const float>(s.v[i].data(), std::size_t(s.v[i].size())), params[i].shape);
  }
  w.metadata(prefix + "step", std::to_string(s.step));
}

inline AdamState<float> read_adam_state(const safetensors::File& f, const Parameters<float>& params,
                                        const std::string& prefix = "adam.") {
  AdamState<float> s;
  const auto it = f.metadata().find(prefix + "step");
  if (it == f.metadata().end())
    throw format_error("checkpoint '" + f.label() + "': no optimiser state (metadata '" + prefix + "step')");
  try {
    std::size_t used = 0;
    s.step = std::stoll(it->second, &used);
    if (used != it->second.size() || s.step < 0) throw std::invalid_argument("trailing");
  } catch (const std::exception&) {
    throw format_error("checkpoint '" + f.label() + "': metadata '" + prefix + "step' is \"" + it->second +
                       "\", expected a non-negative integer");
  }
  for (const auto& p : params) {
    s.m.emplace_back(p.value->rows(), p.value->cols());
    s.v.emplace_back(p.value->rows(), p.value->cols());
  }
  Parameters<float> moments;
  for (std::size_t i = 0; i < params.size(); ++i) {
    moments.push_back({"m." + params[i].name, &s.m[i], nullptr, params[i].shape});
    moments.push_back({"v." + params[i].name, &s.v[i], nullptr, params[i].shape});
  }
  read_parameters(f, moments, prefix);
  return s;
}

}  // namespace victor::nn
