// Similarity policies: values, row-wise and all-pairs forms, and gradients against finite differences.
#include <catch2/catch.hpp>

#include <victor/similarity.hpp>

using namespace victor;

namespace {

template <class S>
void check_forms(const S& s) {
  Matrix a = Matrix::Random(5, 7), b = Matrix::Random(3, 7);
  Matrix all;
  s.pairwise(a, b, all);
  REQUIRE(all.rows() == 5);
  REQUIRE(all.cols() == 3);
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 3; ++j) CHECK(all(i, j) == Approx(s(a.row(i), b.row(j))).margin(1e-5));
  Vector rows;
  s.rowwise(a.topRows(3), b, rows);
  for (int i = 0; i < 3; ++i) CHECK(rows(i) == Approx(s(a.row(i), b.row(i))).margin(1e-6));
  Matrix wrong = Matrix::Random(3, 6);
  CHECK_THROWS_AS(s.pairwise(a, wrong, all), shape_error);
  CHECK_THROWS_AS(s.rowwise(a, b, rows), shape_error);
}

template <class S>
void check_gradient(const S& s) {
  Eigen::RowVectorXd a = Eigen::RowVectorXd::Random(6), b = Eigen::RowVectorXd::Random(6);
  Eigen::RowVectorXd ga, gb;
  s.gradient(a, b, ga, gb);
  const double h = 1e-6;
  for (int k = 0; k < 6; ++k) {
    Eigen::RowVectorXd ap = a, am = a, bp = b, bm = b;
    ap(k) += h, am(k) -= h, bp(k) += h, bm(k) -= h;
    CHECK(ga(k) == Approx((s(ap, b) - s(am, b)) / (2 * h)).epsilon(1e-6));
    CHECK(gb(k) == Approx((s(a, bp) - s(a, bm)) / (2 * h)).epsilon(1e-6));
  }
}

}  // namespace

TEST_CASE("negative L2 is the paper's similarity", "[similarity]") {
  const NegativeL2 s;
  RowVector a(2), b(2);
  a << 0, 0;
  b << 3, 4;
  CHECK(s(a, b) == Approx(-5.0f));
  CHECK(s(a, a) == 0.0f);
  check_forms(s);
  check_gradient(s);
  RowVector ga, gb;
  s.gradient(a, a, ga, gb);  // the subgradient at a == b is zero, not NaN
  CHECK(ga.isZero());
  CHECK(gb.isZero());
}

TEST_CASE("cosine and dot similarities", "[similarity]") {
  RowVector a(3), b(3), zero = RowVector::Zero(3);
  a << 1, 0, 0;
  b << 1, 1, 0;
  CHECK(Cosine{}(a, b) == Approx(1 / std::sqrt(2.0f)));
  CHECK(Cosine{}(a, zero) == 0.0f);
  CHECK(Dot{}(a, b) == 1.0f);
  check_forms(Cosine{});
  check_forms(Dot{});
  check_gradient(Cosine{});
  check_gradient(Dot{});
}
