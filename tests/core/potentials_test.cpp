// Potentials (§4.4) and confidence rules (§4.3).
#include <catch2/catch.hpp>

#include <victor/victor.hpp>

using namespace victor;

TEST_CASE("the hierarchical potential counts preceding motions, the motion and its progress", "[potential]") {
  const auto k = decompose(schemas::paper_sim(), "open the drawer then move the blue block to the drawer");
  const Hierarchical phi;  // lambda_m = 36
  CHECK(phi(k, 0, {0, 0.0f, 1}) == 0.0f);
  CHECK(phi(k, 0, {1, 0.5f, 1}) == Approx(36 * 1.5));
  CHECK(phi(k, 1, {0, 0.0f, 1}) == Approx(36 * 2));  // stage 0 has 2 motions
  CHECK(phi(k, 1, {3, 1.0f, 1}) == Approx(36 * 6));
  CHECK(phi(k, 2, {0, 0.0f, 1}) == Approx(phi.maximum(k)));
  CHECK(phi.maximum(k) == Approx(36 * 6));
  CHECK(Hierarchical{10}(k, 1, {1, 0.25f, 1}) == Approx(10 * 3.25));
}

TEST_CASE("the ablation and baseline potentials", "[potential]") {
  const auto k = decompose(schemas::paper_sim(), "open the box then open the light then pick the blue block");
  CHECK(StageOnly{}(k, 2, {1, 0.7f, 1}) == 2.0f);
  CHECK(StageOnly{}.maximum(k) == 3.0f);
  CHECK(StageMotion{}(k, 2, {1, 0.7f, 1}) == Approx(36 * 4));
  CHECK(StageMotion{}(k, 3, {}) == Approx(36 * 5));
  CHECK(Sparse{}(k, 2, {1, 1, 1}) == 0.0f);
  CHECK(Sparse{}(k, 3, {}) == 1.0f);
}

TEST_CASE("confidence rules: the paper's literal formula and the well-posed one", "[confidence]") {
  // Frame close to motion* (distance 1) and far from arbitrary movement (distance 9).
  const float s_star = -1, s_n = -9;
  CHECK(WellPosedConfidence{}(s_star, s_n) == Approx(0.9));
  CHECK(PaperConfidence{}(s_star, s_n) == Approx(0.1));  // the literal formula inverts it (DESIGN 3)
  CHECK(WellPosedConfidence{}(-9, -1) == Approx(0.1));
  CHECK(WellPosedConfidence{}(0, 0) == 0.5f);
  CHECK(PaperConfidence{}(0, 0) == 0.5f);
}
