// victor: hierarchical vision-instruction correlation rewards (VICtoR, ICLR 2025). Include only this.
#pragma once

#include "victor/concepts.hpp"
#include "victor/encoders.hpp"
#include "victor/error.hpp"
#include "victor/image.hpp"
#include "victor/io.hpp"
#include "victor/knowledge.hpp"
#include "victor/motion.hpp"
#include "victor/nn.hpp"
#include "victor/observation.hpp"
#include "victor/reward.hpp"
#include "victor/similarity.hpp"
#include "victor/stage.hpp"
#include "victor/tensor.hpp"
#include "victor/utf8.hpp"
