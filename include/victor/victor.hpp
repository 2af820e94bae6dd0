// victor: hierarchical vision-instruction correlation rewards (VICtoR, ICLR 2025). Include only this.
#pragma once

#include "victor/concepts.hpp"
#include "victor/error.hpp"
#include "victor/image.hpp"
#include "victor/knowledge.hpp"
#include "victor/motion/confidence.hpp"
#include "victor/motion/oracle_evaluator.hpp"
#include "victor/observation.hpp"
#include "victor/reward.hpp"
#include "victor/similarity.hpp"
#include "victor/stage.hpp"
#include "victor/tensor.hpp"
