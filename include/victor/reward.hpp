// Potentials, shaping and the RewardModel host with its wrappers (§4.4).
#pragma once

#include "victor/reward/normalization.hpp"
#include "victor/reward/potentials.hpp"
#include "victor/reward/reward_model.hpp"
#include "victor/reward/reward_wrapper.hpp"
#include "victor/reward/success_bonus.hpp"
