// Motion and progress (§4.3): confidence rules, the oracle evaluator, and the learned Motion Progress
// Evaluator with its heads, losses, trainer, checkpoints, lambda_m from its progress range and the validation score
// that chooses among trained ones.
#pragma once

#include "victor/motion/checkpoint.hpp"
#include "victor/motion/confidence.hpp"
#include "victor/motion/evaluator.hpp"
#include "victor/motion/lambda_m.hpp"
#include "victor/motion/losses.hpp"
#include "victor/motion/mpe_model.hpp"
#include "victor/motion/oracle_evaluator.hpp"
#include "victor/motion/progress.hpp"
#include "victor/motion/selection.hpp"
#include "victor/motion/text_table.hpp"
#include "victor/motion/trainer.hpp"
#include "victor/motion/training_video.hpp"
#include "victor/motion/validation.hpp"
