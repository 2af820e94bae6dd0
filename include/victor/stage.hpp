// Stage detection (§4.2): object-state estimators and stage-matching rules.
#pragma once

#include "victor/stage/exact_match.hpp"
#include "victor/stage/ground_truth_states.hpp"
#include "victor/stage/robust_match.hpp"
