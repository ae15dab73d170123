// HeldCoordinatesManifold: a manifold with some tangent coordinates held at zero.
#include "se3ba/ceres/held_coordinates.h"

#include <ceres/manifold_test_utils.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>

#include "se3ba/ceres/manifolds.h"
#include "se3ba/core/lie.h"
#include "se3ba/core/matrix_ops.h"

namespace se3ba {
namespace {

constexpr unsigned kSeed = 20261216;
constexpr double kInvariantsTolerance = 1e-10;

Vec12 random_pose(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vec6 v;
  for (int k = 0; k < 6; ++k) v[k] = n(rng);
  return vec(se3_exp(v));
}

TEST(HeldCoordinatesManifold, InvariantsHoldOnTheSE3Manifold) {
  using ceres::HasCorrectMinusJacobianAt;
  using ceres::HasCorrectPlusJacobianAt;
  using ceres::HasCorrectRightMultiplyByPlusJacobianAt;
  using ceres::MinusPlusIsIdentityAt;
  using ceres::MinusPlusJacobianIsIdentityAt;
  using ceres::PlusMinusIsIdentityAt;
  using ceres::Vector;
  using ceres::XMinusXIsZeroAt;
  using ceres::XPlusZeroIsXAt;
  std::mt19937 rng(kSeed);
  for (const std::vector<int>& held :
       {std::vector<int>{0}, std::vector<int>{3, 5}, std::vector<int>{0, 1, 2}}) {
    HeldCoordinatesManifold manifold(make_se3_manifold("matrix", UpdateSide::kLeft), held);
    EXPECT_EQ(manifold.AmbientSize(), 12);
    EXPECT_EQ(manifold.TangentSize(), 6 - static_cast<int>(held.size()));
    for (int trial = 0; trial < 5; ++trial) {
      const Vec12 x = random_pose(rng);
      Eigen::VectorXd delta(manifold.TangentSize()), step(manifold.TangentSize());
      std::normal_distribution<double> n(0.0, 0.5);
      for (int k = 0; k < delta.size(); ++k) delta[k] = n(rng), step[k] = n(rng);
      // y on the submanifold through x (Minus drops the held coordinates: Plus(x, Minus(y, x))
      // = y only for such y).
      Vec12 y;
      ASSERT_TRUE(manifold.Plus(x.data(), step.data(), y.data()));
      EXPECT_THAT_MANIFOLD_INVARIANTS_HOLD(manifold, x, delta, y, kInvariantsTolerance);
    }
  }
}

// Plus moves only the free coordinates: equal to the base Plus with zeros at the held ones.
TEST(HeldCoordinatesManifold, PlusIsTheBasePlusWithHeldCoordinatesZero) {
  std::mt19937 rng(kSeed + 1);
  const auto base = make_se3_manifold("matrix", UpdateSide::kLeft);
  HeldCoordinatesManifold manifold(make_se3_manifold("matrix", UpdateSide::kLeft), {0});
  const Vec12 x = random_pose(rng);
  const double delta[5] = {0.1, -0.2, 0.3, 0.05, -0.4};
  const double full[6] = {0.0, 0.1, -0.2, 0.3, 0.05, -0.4};
  Vec12 a, b;
  ASSERT_TRUE(manifold.Plus(x.data(), delta, a.data()));
  ASSERT_TRUE(base->Plus(x.data(), full, b.data()));
  EXPECT_EQ(a, b);
}

TEST(MakeHeldCoordinatesManifold, EuclideanBaseIsASubsetManifoldAndNothingHeldIsTheBase) {
  const auto subset = make_held_coordinates_manifold(nullptr, 6, {0});
  ASSERT_NE(subset, nullptr);
  EXPECT_NE(dynamic_cast<ceres::SubsetManifold*>(subset.get()), nullptr);
  EXPECT_EQ(subset->TangentSize(), 5);
  EXPECT_EQ(make_held_coordinates_manifold(nullptr, 6, {}), nullptr);
  auto base = make_se3_manifold("quat", UpdateSide::kLeft);
  ceres::Manifold* raw = base.get();
  EXPECT_EQ(make_held_coordinates_manifold(std::move(base), 7, {}).get(), raw);
  const auto held =
      make_held_coordinates_manifold(make_se3_manifold("quat", UpdateSide::kLeft), 7, {0});
  EXPECT_NE(dynamic_cast<HeldCoordinatesManifold*>(held.get()), nullptr);
  EXPECT_EQ(held->TangentSize(), 5);
}

}  // namespace
}  // namespace se3ba
