// Compile-only conformance tests: every policy satisfies its concept, and things that are not
// policies do not (the static_asserts are the test; the TEST_CASE only makes the file visible).
#include <catch2/catch.hpp>

#include <victor/victor.hpp>

namespace {

using namespace victor;

// A minimal encoder pair, to prove the encoder concepts accept user types.
struct FeatureEncoder {
  std::size_t dim() const { return 4; }
  void encode(std::span<const ImageView> batch, Matrix& out) const { out.setZero(Eigen::Index(batch.size()), 4); }
};
struct WordCounter {
  std::size_t dim() const { return 1; }
  void encode(std::span<const std::string> texts, Matrix& out) const { out.setZero(Eigen::Index(texts.size()), 1); }
};
struct NoDim {
  void encode(std::span<const ImageView>, Matrix&) const {}
};
struct WrongInput {
  std::size_t dim() const { return 1; }
  void encode(std::span<const int>, Matrix&) const {}
};
struct MatcherWithoutState {
  StageIndex match(const TaskKnowledge&, const ObjectStates&) const { return 0; }
};
struct PotentialWithoutMaximum {
  float operator()(const TaskKnowledge&, StageIndex, const MotionEstimate&) const { return 0; }
};
struct EvaluatorWithoutWorkspace {
  struct task_type {};
  task_type prepare(const TaskKnowledge&) const { return {}; }
};

static_assert(ImageEncoder<FeatureEncoder>);
static_assert(!ImageEncoder<WordCounter>);
static_assert(!ImageEncoder<NoDim>);
static_assert(!ImageEncoder<WrongInput>);
static_assert(TextEncoder<WordCounter>);
static_assert(!TextEncoder<FeatureEncoder>);
static_assert(!TextEncoder<int>);

static_assert(SimilarityFunction<NegativeL2>);
static_assert(SimilarityFunction<Cosine>);
static_assert(SimilarityFunction<Dot>);
static_assert(!SimilarityFunction<int>);
static_assert(!SimilarityFunction<Hierarchical>);

static_assert(StageMatchingRule<ExactMatch>);
static_assert(StageMatchingRule<RobustMatch>);
static_assert(!StageMatchingRule<MatcherWithoutState>);
static_assert(!StageMatchingRule<NegativeL2>);

static_assert(StateEstimator<GroundTruthStates>);
static_assert(!StateEstimator<ExactMatch>);

static_assert(MotionEvaluator<OracleMotionEvaluator>);
static_assert(!MotionEvaluator<EvaluatorWithoutWorkspace>);
static_assert(!MotionEvaluator<GroundTruthStates>);

static_assert(ConfidenceRule<PaperConfidence>);
static_assert(ConfidenceRule<WellPosedConfidence>);
static_assert(!ConfidenceRule<ExactMatch>);

static_assert(PotentialFormula<Hierarchical>);
static_assert(PotentialFormula<StageOnly>);
static_assert(PotentialFormula<StageMotion>);
static_assert(PotentialFormula<Sparse>);
static_assert(!PotentialFormula<PotentialWithoutMaximum>);
static_assert(!PotentialFormula<PaperConfidence>);

}  // namespace

TEST_CASE("policy concepts are checked at compile time", "[concepts]") {
  // Reaching run time means every static_assert above held; check one policy does what its concept says.
  const FeatureEncoder e;
  Matrix out;
  const std::vector<ImageView> frames(3);
  e.encode(frames, out);
  CHECK(out.rows() == 3);
  CHECK(out.cols() == Eigen::Index(e.dim()));
}
