// Proximal Policy Optimisation (Schulman et al. 2017) for discrete actions over a batch of
// environments: rollouts, GAE, the clipped surrogate with an entropy bonus and a value loss,
// minibatch epochs with Adam; Table 12's settings by default (lr 3e-3, gamma 0.99, reward normalisation
// as VecNormalize does it, through victor::RewardNormalization).
#pragma once

#include <algorithm>
#include <concepts>
#include <cstdint>
#include <functional>
#include <numeric>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "actor_critic.hpp"
#include "observation_normaliser.hpp"
#include "victor/error.hpp"
#include "victor/reward/normalization.hpp"

namespace victor::rl {

// The result of stepping every environment once. An environment whose episode ended has been reset:
// its `obs` row is the next episode's first observation and `final_obs` holds the last one.
struct VecStep {
  Mat<float> obs, final_obs;  // envs x obs_dim
  std::vector<float> reward;
  std::vector<std::uint8_t> terminated;  // the episode ended by itself (success): no bootstrap
  std::vector<std::uint8_t> truncated;   // the time limit ended it: bootstrap from final_obs
  std::vector<std::uint8_t> success;     // the episode that ended here succeeded
};

template <class E>
concept VecEnv = requires(E& e, Mat<float>& obs, std::span<const int> actions, VecStep& out) {
  { e.size() } -> std::convertible_to<std::size_t>;
  { e.obs_dim() } -> std::convertible_to<int>;
  { e.actions() } -> std::convertible_to<int>;
  e.reset(obs);         // starts every environment, writes the first observations
  e.step(actions, out);  // one action per environment
};

struct PpoConfig {
  // SB3's GAE lambda. 0.98, which sees further past a fall of the reward, took victor's 11-task sum (3 PPO seeds,
  // video set 0) from 5.42 to 3.82 and victor-oracle's from 10.45 to 9.95; 1.0 took the oracle's to 8.27.
  double lr = 3e-3, gamma = 0.99, gae_lambda = 0.95;
  double clip = 0.2, entropy = 0.01, value = 0.5, max_grad_norm = 0.5;
  // When set, the entropy bonus moves linearly with the steps taken, from `entropy` at the start to this at the
  // end of training: explore early, commit late.
  std::optional<double> entropy_final;
  int steps_per_env = 128;  // rollout length per update
  // SB3's 10 epochs per 2048-step rollout; minibatches of 256 rather than SB3's 64 learn as fast per
  // environment step here and cost a quarter of the updates.
  int epochs = 10;
  int minibatch = 256;
  std::vector<int> hidden = {64, 64};
  bool normalise_rewards = true;
  // VecNormalize's other half, on by default in SB3: the policy and value read each feature of the
  // observation shifted and scaled by its running statistics over training (ObservationNormaliser). Off: on
  // the toy world (3 PPO seeds, video set 0) it took victor's 11-task success sum from 5.42 to 3.35 and
  // victor-oracle's from 10.45 to 9.36 (issue 5's notes). A likely cause: a flag that stays 0 for most of
  // training (the block held, the light on) has a variance near 0, so the first times it turns 1 the networks
  // read the clip, 10.
  bool normalise_observations = false;
};

// Reported after every update.
struct PpoProgress {
  long env_steps = 0;
  int episodes = 0;             // episodes that ended during this update's rollout
  double success_rate = 0;      // among them
  double mean_raw_return = 0;   // before normalisation
};

class Ppo {
 public:
  Ppo(const PpoConfig& config, int obs_dim, int actions, std::uint64_t seed)
      : config_(config), rng_(seed), model_(ActorCriticShape{obs_dim, actions, config.hidden}, rng_),
        params_(model_.parameters()), adam_{.lr = config.lr}, adam_state_(adam_.make_state(params_)) {
    if (config.normalise_observations) observations_.emplace(obs_dim);
  }

  Ppo(const Ppo&) = delete;  // params_ points into model_
  Ppo& operator=(const Ppo&) = delete;

  // The policy's actions for raw observations `obs` (one row per environment, as VecEnv gives them), read as in
  // training, through the observation normaliser when it is on: the most likely action when `greedy`, otherwise
  // sampled. Throws victor::shape_error for observations of another width than the policy's.
  void act(const Mat<float>& obs, bool greedy, std::vector<int>& actions) {
    if (obs.cols() != model_.obs_dim())
      throw shape_error("Ppo::act: observations have " + std::to_string(obs.cols()) + " features, the policy reads " +
                        std::to_string(model_.obs_dim()));
    Mat<float> input, probs, log_probs;
    ActorCritic::Tape tape;
    model_.forward(policy_input(obs, input), tape);
    log_softmax(tape.logits, probs, log_probs);
    actions.resize(static_cast<std::size_t>(obs.rows()));
    for (Eigen::Index r = 0; r < obs.rows(); ++r) {
      Eigen::Index best = 0;
      probs.row(r).maxCoeff(&best);
      actions[static_cast<std::size_t>(r)] =
          greedy ? static_cast<int>(best)
                 : sample_categorical(&probs(r, 0), static_cast<int>(probs.cols()), rng_.uniform());
    }
  }

  // The entropy bonus of the update at `done`, the fraction of training's steps taken.
  double entropy_at(double done) const {
    return config_.entropy_final ? config_.entropy + (*config_.entropy_final - config_.entropy) * done : config_.entropy;
  }

  // Trains for at least `total_steps` environment steps (whole rollouts), calling `report` after each update.
  template <VecEnv E>
  void train(E& env, long total_steps, const std::function<void(const PpoProgress&)>& report = {}) {
    const int n = static_cast<int>(env.size()), T = config_.steps_per_env, d = env.obs_dim();
    const RewardNormalization normalisation{.gamma = static_cast<float>(config_.gamma)};
    auto normaliser = normalisation.make_state(static_cast<std::size_t>(n));
    std::vector<StepInfo> infos(static_cast<std::size_t>(n));
    Mat<float> obs, input;
    env.reset(obs);
    if (observations_) observations_->update(obs);
    Rollout ro;
    ro.obs.resize(T * n, d);
    ro.actions.resize(static_cast<std::size_t>(T * n));
    ro.log_probs.resize(T * n);
    ro.values.resize(T * n);
    ro.rewards.resize(T * n);
    ro.dones.resize(T * n);
    std::vector<double> episode_return(static_cast<std::size_t>(n), 0.0);
    std::vector<int> actions(static_cast<std::size_t>(n));
    std::vector<std::uint8_t> done(static_cast<std::size_t>(n));
    VecStep step;
    ActorCritic::Tape tape;
    Mat<float> probs, log_probs;
    long steps = 0;
    while (steps < total_steps) {
      PpoProgress progress;
      double return_sum = 0;
      int successes = 0;
      for (int t = 0; t < T; ++t) {
        const Mat<float>& x = policy_input(obs, input);
        model_.forward(x, tape);
        log_softmax(tape.logits, probs, log_probs);
        for (int i = 0; i < n; ++i) {
          const int a = sample_categorical(&probs(i, 0), static_cast<int>(probs.cols()), rng_.uniform());
          actions[static_cast<std::size_t>(i)] = a;
          ro.obs.row(t * n + i) = x.row(i);
          ro.actions[static_cast<std::size_t>(t * n + i)] = a;
          ro.log_probs(t * n + i) = log_probs(i, a);
          ro.values(t * n + i) = tape.values(i, 0);
        }
        env.step(actions, step);
        if (observations_) observations_->update(step.obs);
        for (int i = 0; i < n; ++i) {
          const auto k = static_cast<std::size_t>(i);
          done[k] = step.terminated[k] || step.truncated[k];
          episode_return[k] += step.reward[k];
          if (done[k]) {
            ++progress.episodes;
            successes += step.success[k];
            return_sum += episode_return[k];
            episode_return[k] = 0;
          }
        }
        if (config_.normalise_rewards) normalise(normalisation, normaliser, infos, step.reward, done);
        bootstrap_truncated(step, tape);
        for (int i = 0; i < n; ++i) {
          ro.rewards(t * n + i) = step.reward[static_cast<std::size_t>(i)];
          ro.dones(t * n + i) = done[static_cast<std::size_t>(i)];
        }
        obs = step.obs;
      }
      model_.forward(policy_input(obs, input), tape);
      advantages(ro, tape.values, n, T);
      update(ro, entropy_at(static_cast<double>(steps) / static_cast<double>(total_steps)));
      steps += static_cast<long>(T) * n;
      progress.env_steps = steps;
      if (progress.episodes > 0) {
        progress.success_rate = static_cast<double>(successes) / progress.episodes;
        progress.mean_raw_return = return_sum / progress.episodes;
      }
      if (report) report(progress);
    }
  }

  // Success rate of the first episode of every environment of `env` (one episode each, so long and
  // short episodes weigh the same). Greedy takes the most likely action, otherwise it is sampled.
  // `on_end(i)` runs once per environment, on the step that ends its episode, while `env` still holds
  // what that step read (TaskEnv::potentials: the potential of the episode's last observation).
  template <VecEnv E>
  double evaluate(E& env, bool greedy, const std::function<void(std::size_t)>& on_end = {}) {
    const auto n = env.size();
    Mat<float> obs;
    env.reset(obs);
    std::vector<std::uint8_t> finished(n, 0);
    std::vector<int> actions(n);
    std::size_t finished_count = 0, successes = 0;
    VecStep step;
    while (finished_count < n) {
      act(obs, greedy, actions);
      env.step(actions, step);
      for (std::size_t i = 0; i < n; ++i)
        if (!finished[i] && (step.terminated[i] || step.truncated[i])) {
          finished[i] = 1;
          ++finished_count;
          successes += step.success[i];
          if (on_end) on_end(i);
        }
      obs = step.obs;
    }
    return static_cast<double>(successes) / static_cast<double>(n);
  }

 private:
  struct Rollout {
    Mat<float> obs;
    std::vector<int> actions;
    Eigen::VectorXf log_probs, values, rewards, dones, advantages, returns;
  };

  // VecNormalize's reward scaling through victor's RewardNormalization; returns restart at episode ends.
  static void normalise(const RewardNormalization& rn, RewardNormalization::state_type& state, std::vector<StepInfo>& infos,
                        std::vector<float>& rewards, const std::vector<std::uint8_t>& done) {
    for (std::size_t i = 0; i < rewards.size(); ++i) infos[i].reward = rewards[i];
    rn.apply({}, infos, state);
    for (std::size_t i = 0; i < rewards.size(); ++i) {
      rewards[i] = infos[i].reward;
      if (done[i]) rn.reset(state, i);
    }
  }

  // What the networks read of raw observations: themselves, or normalised into `scratch` by the statistics so far
  // (frozen outside training).
  const Mat<float>& policy_input(const Mat<float>& obs, Mat<float>& scratch) const {
    if (!observations_) return obs;
    observations_->apply(obs, scratch);
    return scratch;
  }

  // A time-limit end is not a real end: add gamma·V(final observation), as SB3 does.
  void bootstrap_truncated(VecStep& step, ActorCritic::Tape& tape) {
    bool any = false;
    for (auto t : step.truncated) any = any || t;
    if (!any) return;
    Mat<float> input;
    model_.forward(policy_input(step.final_obs, input), tape);
    for (std::size_t i = 0; i < step.truncated.size(); ++i)
      if (step.truncated[i] && !step.terminated[i])
        step.reward[i] += static_cast<float>(config_.gamma) * tape.values(static_cast<Eigen::Index>(i), 0);
  }

  // Generalised advantage estimation (Schulman et al. 2016) over the rollout, row t*n + i.
  void advantages(Rollout& ro, const Mat<float>& last_values, int n, int T) const {
    const auto g = static_cast<float>(config_.gamma), gl = static_cast<float>(config_.gamma * config_.gae_lambda);
    ro.advantages.resize(T * n);
    for (int i = 0; i < n; ++i) {
      float gae = 0;
      for (int t = T - 1; t >= 0; --t) {
        const int k = t * n + i;
        const float next_value = t == T - 1 ? last_values(i, 0) : ro.values(k + n);
        const float live = 1.f - ro.dones(k);
        const float delta = ro.rewards(k) + g * next_value * live - ro.values(k);
        gae = delta + gl * live * gae;
        ro.advantages(k) = gae;
      }
    }
    ro.returns = ro.advantages + ro.values;
  }

  // Minibatch epochs on L = -min(r·A, clip(r)·A) - c_e·H + c_v·(V - R)², minimised with Adam.
  void update(const Rollout& ro, double entropy) {
    const int total = static_cast<int>(ro.obs.rows()), mb = std::min(config_.minibatch, total);
    std::vector<int> order(static_cast<std::size_t>(total));
    std::iota(order.begin(), order.end(), 0);
    Mat<float> obs(mb, ro.obs.cols()), probs, log_probs, dlogits, dvalues(mb, 1);
    Eigen::VectorXf adv(mb);
    ActorCritic::Tape tape;
    const auto eps = static_cast<float>(config_.clip), ce = static_cast<float>(entropy),
               cv = static_cast<float>(config_.value);
    for (int epoch = 0; epoch < config_.epochs; ++epoch) {
      for (int i = total - 1; i > 0; --i)
        std::swap(order[static_cast<std::size_t>(i)], order[rng_.index(static_cast<std::uint64_t>(i) + 1)]);
      for (int start = 0; start + mb <= total; start += mb) {
        for (int j = 0; j < mb; ++j) {
          const int k = order[static_cast<std::size_t>(start + j)];
          obs.row(j) = ro.obs.row(k);
          adv(j) = ro.advantages(k);
        }
        // Per-minibatch advantage normalisation, as SB3 does.
        const float mean = adv.mean();
        const float sd = std::sqrt((adv.array() - mean).square().mean());
        adv = (adv.array() - mean) / (sd + 1e-8f);
        model_.forward(obs, tape);
        log_softmax(tape.logits, probs, log_probs);
        dlogits.resize(mb, probs.cols());
        const float inv = 1.f / static_cast<float>(mb);
        for (int j = 0; j < mb; ++j) {
          const int k = order[static_cast<std::size_t>(start + j)];
          const int a = ro.actions[static_cast<std::size_t>(k)];
          const float ratio = std::exp(log_probs(j, a) - ro.log_probs(k));
          // The surrogate's gradient vanishes where the clipped term is the smaller one.
          const bool clipped = (adv(j) > 0 && ratio > 1 + eps) || (adv(j) < 0 && ratio < 1 - eps);
          const float dlogp = clipped ? 0.f : -ratio * adv(j) * inv;
          float entropy = 0;
          for (int c = 0; c < probs.cols(); ++c) entropy -= probs(j, c) * log_probs(j, c);
          for (int c = 0; c < probs.cols(); ++c) {
            // d(log pi(a))/dz_c = [c == a] - p_c;  dH/dz_c = -p_c (log p_c + H).
            const float dlogp_dz = (c == a ? 1.f : 0.f) - probs(j, c);
            const float dh_dz = -probs(j, c) * (log_probs(j, c) + entropy);
            dlogits(j, c) = dlogp * dlogp_dz - ce * inv * dh_dz;
          }
          dvalues(j, 0) = cv * 2.f * (tape.values(j, 0) - ro.returns(k)) * inv;
        }
        nn::zero_grad(params_);
        model_.backward(obs, tape, dlogits, dvalues);
        nn::clip_grad_norm(params_, static_cast<float>(config_.max_grad_norm));
        adam_.update(params_, adam_state_);
      }
    }
  }

  PpoConfig config_;
  nn::Rng rng_;
  ActorCritic model_;
  nn::Parameters<float> params_;
  nn::Adam adam_;
  nn::AdamState<float> adam_state_;
  std::optional<ObservationNormaliser> observations_;  // when PpoConfig::normalise_observations
};

}  // namespace victor::rl
