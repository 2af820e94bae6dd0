// Progress rules of the Motion Progress Evaluator (§4.3, eq. for progress): how S(p, l^motion) becomes
// MotionEstimate::progress, the fraction of the motion done that the potential multiplies by lambda_m.
#pragma once

#include <algorithm>

namespace victor {

// The well-posed reading (DESIGN ambiguity 2): clamp(1 + S/lambda_m, 0, 1), i.e. (lambda_m + S)/lambda_m, so
// lambda_m·progress = clamp(lambda_m + S, 0, lambda_m): 1 at the text embedding, falling with distance.
struct WellPosedProgress {
  float lambda_m = 36;
  float operator()(float s) const { return std::clamp(1.0f + s / lambda_m, 0.0f, 1.0f); }
};

// The paper as written: progress = S(p, l^motion), here divided by lambda_m to be a fraction; <= 0 under -L2.
struct PaperProgress {
  float lambda_m = 36;
  float operator()(float s) const { return s / lambda_m; }
};

}  // namespace victor
