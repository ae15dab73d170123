// Tests of core/projection.h (Appendix A [Blanco10]): the pinhole model and the Jacobians of
// h(e^ε⊕A⊕p) and h(p⊖(e^ε⊕A)), against central differences THROUGH se3_exp and Jet autodiff,
// for points near the image border and at depths from 5 cm to 200 m.
#include "se3ba/core/projection.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "common/matchers.h"
#include "common/numeric_diff.h"
#include "common/random_poses.h"
#include "se3ba/core/lie.h"
#include "se3ba/core/manifold_jacobians.h"
#include "se3ba/core/matrix_ops.h"

// In the helpers' namespace (tests/common): they need no using-declarations.
namespace se3ba::testing {
namespace {

constexpr double kTolDiff = 1e-7;  // analytic vs central differences (relative)
constexpr double kTolJet = 1e-10;  // analytic vs Jet autodiff (relative)

constexpr PinholeIntrinsics kCam{500.0, 510.0, 320.0, 240.0};
constexpr double kWidth = 640.0;
constexpr double kHeight = 480.0;

// A camera-frame point whose pixel is inside the 640×480 image (every other one within
// 1e-3 px of a border or corner) at a depth log-uniform in [0.05, 200].
Vec3 camera_point(std::mt19937& rng, int i) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::uniform_real_distribution<double> log_depth(std::log10(0.05), std::log10(200.0));
  double u = kWidth * u01(rng);
  double v = kHeight * u01(rng);
  const double edge = 1e-3 * u01(rng);
  switch (i % 8) {
    case 1:
      u = edge;
      break;
    case 3:
      u = kWidth - edge;
      break;
    case 5:
      v = edge;
      break;
    case 7:
      u = kWidth - edge, v = kHeight - edge;
      break;
    default:
      break;
  }
  const double z = std::pow(10.0, log_depth(rng));
  return Vec3((u - kCam.cx) * z / kCam.fx, (v - kCam.cy) * z / kCam.fy, z);
}

const Vec6 kZero6 = Vec6::Zero();

// A and p of a failing case.
std::string pose(const PoseMat& A, const Vec3& p) {
  return "A =\n" + matrix_str(A) + "\np = " + matrix_str(p.transpose());
}

class ProjectionTest : public ::testing::Test {
 protected:
  std::mt19937 rng_{kSeed};
  std::vector<PoseMat> poses_ = test_poses(rng_);
};

TEST_F(ProjectionTest, PinholeMatchesIntrinsicMatrix) {  // (A.1)-(A.2)
  Mat3 M;
  M << kCam.fx, 0, kCam.cx, 0, kCam.fy, kCam.cy, 0, 0, 1;
  for (int i = 0; i < 200; ++i) {
    const Vec3 p = camera_point(rng_, i);
    const Vec3 m = M * p;
    const Vec2 uv = project_pinhole(p, kCam);
    ASSERT_LT(relative_error(uv, Vec2(m.head<2>() / m.z())), 1e-14) << matrix_str(p.transpose());
    ASSERT_GE(uv.x(), -1e-9);
    ASSERT_LE(uv.x(), kWidth + 1e-9);
    ASSERT_GE(uv.y(), -1e-9);
    ASSERT_LE(uv.y(), kHeight + 1e-9);
  }
}

TEST_F(ProjectionTest, PinholeJacobianMatchesDifferences) {  // (A.3)
  for (int i = 0; i < 200; ++i) {
    const Vec3 p = camera_point(rng_, i);
    Mat<2, 3> J_uv_p;
    const Vec2 uv = project_pinhole(p, kCam, &J_uv_p);
    ASSERT_EQ(uv, project_pinhole(p, kCam));  // the Jacobian request does not change the value
    const auto f = [](const auto& x) {
      using T = ScalarOf<decltype(x)>;
      return project_pinhole(Vec3T<T>(x), kCam);
    };
    ASSERT_TRUE(matches_both_oracles(J_uv_p, f, p, kTolDiff, kTolJet))
        << "p = " << matrix_str(p.transpose());
  }
}

TEST_F(ProjectionTest, ExpAPJacobiansMatchDifferences) {  // (A.6), (A.8)
  for (size_t i = 0; i < poses_.size(); ++i) {
    const PoseMat& A = poses_[i];
    const Vec3 g = camera_point(rng_, static_cast<int>(i));
    const Vec3 p = inverse_compose_point(g, A);  // A ⊕ p = g
    Mat<2, 3> J_uv_p;
    Mat<2, 6> J_uv_eps;
    const Vec2 uv = project_exp_A_p(A, p, kCam, &J_uv_p, &J_uv_eps);
    ASSERT_LT(relative_error(uv, project_pinhole(g, kCam)), 1e-12);
    const auto f_eps = [&](const auto& eps) {
      using T = ScalarOf<decltype(eps)>;
      const PoseMatT<T> eA = compose(se3_exp(eps), PoseMatT<T>(A.cast<T>()));
      return project_pinhole(compose_point(eA, Vec3T<T>(p.cast<T>())), kCam);
    };
    const auto f_p = [&](const auto& x) {
      using T = ScalarOf<decltype(x)>;
      return project_pinhole(compose_point(PoseMatT<T>(A.cast<T>()), Vec3T<T>(x)), kCam);
    };
    ASSERT_TRUE(matches_both_oracles(J_uv_eps, f_eps, kZero6, kTolDiff, kTolJet)) << pose(A, p);
    ASSERT_TRUE(matches_both_oracles(J_uv_p, f_p, p, kTolDiff, kTolJet)) << pose(A, p);
  }
}

TEST_F(ProjectionTest, PMinusExpAJacobiansMatchDifferences) {  // (A.11), (A.13)
  for (size_t i = 0; i < poses_.size(); ++i) {
    const PoseMat& A = poses_[i];
    const Vec3 l = camera_point(rng_, static_cast<int>(i));
    const Vec3 p = compose_point(A, l);  // p ⊖ A = l
    Mat<2, 3> J_uv_p;
    Mat<2, 6> J_uv_eps;
    const Vec2 uv = project_p_minus_exp_A(p, A, kCam, &J_uv_p, &J_uv_eps);
    ASSERT_LT(relative_error(uv, project_pinhole(l, kCam)), 1e-12);
    const auto f_eps = [&](const auto& eps) {
      using T = ScalarOf<decltype(eps)>;
      const PoseMatT<T> eA = compose(se3_exp(eps), PoseMatT<T>(A.cast<T>()));
      return project_pinhole(inverse_compose_point(Vec3T<T>(p.cast<T>()), eA), kCam);
    };
    const auto f_p = [&](const auto& x) {
      using T = ScalarOf<decltype(x)>;
      return project_pinhole(inverse_compose_point(Vec3T<T>(x), PoseMatT<T>(A.cast<T>())), kCam);
    };
    ASSERT_TRUE(matches_both_oracles(J_uv_eps, f_eps, kZero6, kTolDiff, kTolJet)) << pose(A, p);
    ASSERT_TRUE(matches_both_oracles(J_uv_p, f_p, p, kTolDiff, kTolJet)) << pose(A, p);
  }
}

TEST_F(ProjectionTest, JacobiansAreOptionalAndIndependent) {
  const PoseMat& A = poses_[3];
  const Vec3 p = inverse_compose_point(camera_point(rng_, 0), A);
  Mat<2, 3> J_uv_p, J_uv_p_only;
  Mat<2, 6> J_uv_eps, J_uv_eps_only;
  const Vec2 uv = project_exp_A_p(A, p, kCam, &J_uv_p, &J_uv_eps);
  EXPECT_EQ(project_exp_A_p(A, p, kCam), uv);
  EXPECT_EQ(project_exp_A_p(A, p, kCam, &J_uv_p_only), uv);
  EXPECT_EQ(project_exp_A_p(A, p, kCam, nullptr, &J_uv_eps_only), uv);
  EXPECT_EQ(J_uv_p_only, J_uv_p);
  EXPECT_EQ(J_uv_eps_only, J_uv_eps);
  const Vec2 uv2 = project_p_minus_exp_A(p, A, kCam, &J_uv_p, &J_uv_eps);
  EXPECT_EQ(project_p_minus_exp_A(p, A, kCam), uv2);
  EXPECT_EQ(project_p_minus_exp_A(p, A, kCam, &J_uv_p_only), uv2);
  EXPECT_EQ(project_p_minus_exp_A(p, A, kCam, nullptr, &J_uv_eps_only), uv2);
  EXPECT_EQ(J_uv_p_only, J_uv_p);
  EXPECT_EQ(J_uv_eps_only, J_uv_eps);
}

TEST_F(ProjectionTest, TemplatedForwardVersionsMatchDouble) {
  using J6 = ceres::Jet<double, 6>;
  for (size_t i = 0; i < poses_.size(); ++i) {
    const PoseMat& A = poses_[i];
    const Vec3 p = inverse_compose_point(camera_point(rng_, static_cast<int>(i)), A);
    const PoseMatT<J6> Aj = A.cast<J6>();
    const Vec3T<J6> pj = p.cast<J6>();
    const VecT<J6, 2> uv1 = project_exp_A_p(Aj, pj, kCam);
    const VecT<J6, 2> uv2 = project_p_minus_exp_A(pj, Aj, kCam);
    ASSERT_LT(relative_error(Vec2(uv1[0].a, uv1[1].a), project_exp_A_p(A, p, kCam)), 1e-12);
    ASSERT_LT(relative_error(Vec2(uv2[0].a, uv2[1].a), project_p_minus_exp_A(p, A, kCam)), 1e-12);
  }
}

// The 2×6 expansion printed under (A.8), term by term: it is correct (same tangent order [t; ω],
// same sign as the compact J_h·[I₃ | −[g]×]).
TEST_F(ProjectionTest, PrintedExpansionOfA8IsCorrect) {
  for (size_t i = 0; i < poses_.size(); ++i) {
    const PoseMat& A = poses_[i];
    const Vec3 g = camera_point(rng_, static_cast<int>(i));
    const Vec3 p = inverse_compose_point(g, A);
    Mat<2, 6> J_uv_eps;
    project_exp_A_p(A, p, kCam, nullptr, &J_uv_eps);
    const double fx = kCam.fx, fy = kCam.fy, gx = g.x(), gy = g.y(), gz = g.z();
    Mat<2, 6> printed;
    printed << fx / gz, 0, -fx * gx / (gz * gz), -fx * gx * gy / (gz * gz),
        fx * (1 + gx * gx / (gz * gz)), -fx * gy / gz,  //
        0, fy / gz, -fy * gy / (gz * gz), -fy * (1 + gy * gy / (gz * gz)), fy * gx * gy / (gz * gz),
        fy * gx / gz;
    ASSERT_LT(relative_error(printed, J_uv_eps), 1e-12) << "g = " << matrix_str(g.transpose());
  }
}

// (A.13) says "with this last term given by Eq. (10.20)": with the printed EXPANSION of (10.20)
// (ω block R_Aᵀ·[p + t_A]×) it is wrong; with the compact (10.20) it is right.
TEST_F(ProjectionTest, A13IsRightOnlyWithTheCompactFormOf10_20) {
  int wrong = 0;
  for (size_t i = 0; i < poses_.size(); ++i) {
    const PoseMat& A = poses_[i];
    const Vec3 p = compose_point(A, camera_point(rng_, static_cast<int>(i)));
    Mat<2, 3> J_uv_l;
    project_pinhole(inverse_compose_point(p, A), kCam, &J_uv_l);
    Mat<2, 6> J_uv_eps;
    project_p_minus_exp_A(p, A, kCam, nullptr, &J_uv_eps);
    const Mat<2, 6> with_compact = J_uv_l * d_p_minus_exp_D_d_eps(p, A);
    ASSERT_LT(relative_error(with_compact, J_uv_eps), 1e-12);
    Mat<3, 6> printed_10_20 = d_p_minus_exp_D_d_eps(p, A);
    printed_10_20.rightCols<3>() = A.leftCols<3>().transpose() * hat(Vec3(p + A.col(3)));
    if (A.col(3).norm() > 1e-3) {
      ASSERT_GT(relative_error(Mat<2, 6>(J_uv_l * printed_10_20), J_uv_eps), 1e-4);
      ++wrong;
    }
  }
  EXPECT_GT(wrong, 100);
}

}  // namespace
}  // namespace se3ba::testing
