// Stage detection (§4.2): object-state estimators (ground truth, or detector boxes -> crops ->
// object-state classifier) and stage-matching rules.
#pragma once

#include "victor/stage/classifier_states.hpp"
#include "victor/stage/crop.hpp"
#include "victor/stage/detector.hpp"
#include "victor/stage/exact_match.hpp"
#include "victor/stage/ground_truth_states.hpp"
#include "victor/stage/robust_match.hpp"
#include "victor/stage/state_classifier.hpp"
