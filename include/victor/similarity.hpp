// Similarity policies: NegativeL2 (the paper's), Cosine and Dot.
#pragma once

#include "victor/similarity/cosine.hpp"
#include "victor/similarity/dot.hpp"
#include "victor/similarity/negative_l2.hpp"
