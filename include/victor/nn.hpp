// victor's small neural-network building blocks: Linear, activations, Mlp, named parameters, Adam,
// seeded initialisation and safetensors checkpoints; exact analytic backward passes on any scalar.
//
// Use for an actor-critic (PPO) on a state vector, in float:
//   nn::Rng rng(seed);
//   nn::Mlp<float> actor({obs_dim, 64, 64, n_actions}, nn::Activation::tanh, rng);
//   nn::Mlp<float> critic({obs_dim, 64, 64, 1}, nn::Activation::tanh, rng);
//   nn::Parameters<float> params;
//   actor.collect(params, "actor.");  critic.collect(params, "critic.");   // names for checkpoints
//   nn::Adam adam{.lr = 3e-3};  auto opt = adam.make_state(params);
//   nn::MlpTape<float> ta, tc;  nn::Mat<float> logits, values;
//   actor.forward(obs, logits, ta);  critic.forward(obs, values, tc);       // obs: batch x obs_dim
//   // ... compute dL/dlogits (batch x n_actions) and dL/dvalues (batch x 1) yourself ...
//   nn::zero_grad(params);
//   actor.backward(obs, ta, dlogits, nullptr);  critic.backward(obs, tc, dvalues, nullptr);
//   nn::clip_grad_norm(params, 0.5f);  adam.update(params, opt);
// backward ACCUMULATES into the gradients (call zero_grad first) and needs the tape of the matching
// forward. `collect` hands out pointers into the module: collect after the module is in its final place.
// Save with nn::write_parameters / nn::write_adam_state into a safetensors::Writer, load with read_*.
#pragma once

#include "victor/nn/activation.hpp"
#include "victor/nn/adam.hpp"
#include "victor/nn/checkpoint.hpp"
#include "victor/nn/linear.hpp"
#include "victor/nn/mlp.hpp"
#include "victor/nn/parameter.hpp"
#include "victor/nn/random.hpp"
