// Confidence rules of the Motion Progress Evaluator (§4.3): how sure it is that the frame shows
// motion* rather than arbitrary movement, compared with lambda_c.
#pragma once

#include <cmath>

namespace victor {

// The paper's formula as written: S(m, l*) / (S(m, l*) + S(m, l^n)). With S = -L2 both terms are
// negative, so it grows when motion* is the FARTHER text (DESIGN ambiguity 3); kept for fidelity.
struct PaperConfidence {
  float operator()(float s_star, float s_n) const {
    const float denominator = s_star + s_n;
    return denominator != 0.0f ? s_star / denominator : 0.5f;
  }
};

// The well-posed reading: d_n / (d* + d_n) with distances d = -S, near 1 when the frame is much
// closer to motion* than to "arbitrary movement", 1/2 when equally close.
struct WellPosedConfidence {
  float operator()(float s_star, float s_n) const {
    const float d_star = std::fabs(s_star), d_n = std::fabs(s_n);
    const float denominator = d_star + d_n;
    return denominator > 0.0f ? d_n / denominator : 0.5f;
  }
};

}  // namespace victor
