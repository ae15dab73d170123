// Numerical stress: exp/log at θ = π exactly and within 1e-12 of it, quaternions of
// norm 1e-300 and 1e300, YPR at pitch exactly ±π/2, and solves whose start puts points behind
// the cameras or whose cost overflows. Each must give a defined outcome: a finite, accurate
// result, or a typed error / a reported failure, never NaN.
#include <ceres/rotation.h>
#include <ceres/solver.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "common/numeric_diff.h"
#include "common/scenes.h"
#include "robustness_util.h"
#include "se3ba/core/conversions.h"
#include "se3ba/core/errors.h"
#include "se3ba/core/lie.h"
#include "se3ba/core/quaternion.h"
#include "se3ba/io/bal_io.h"
#include "se3ba/io/ply.h"
#include "se3ba/problems/builder.h"
#include "se3ba/problems/camera_models.h"
#include "se3ba/problems/generator.h"
#include "se3ba/problems/parameterization.h"

namespace se3ba {
namespace {

constexpr double kPi = M_PI;

// Unit rotation axes: the coordinate axes (both signs), diagonals, and random ones.
std::vector<Vec3> axes() {
  std::vector<Vec3> out = {Vec3::UnitX(),        Vec3::UnitY(),      Vec3::UnitZ(),
                           -Vec3::UnitX(),       -Vec3::UnitY(),     -Vec3::UnitZ(),
                           Vec3(1, 1, 1),        Vec3(1, -1, 0),     Vec3(0, 1e-9, 1),
                           Vec3(-2, 1e-13, 0.5), Vec3(1e-300, 0, -1)};
  std::mt19937 rng(testing::kSeed);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 40; ++i) out.emplace_back(n(rng), n(rng), n(rng));
  for (Vec3& a : out) a.normalize();
  return out;
}

// R = 2nnᵀ − I: the rotation by exactly π about n (exp(π·n) is only within 1e-16 of it).
Mat3 rotation_by_pi(const Vec3& n) { return 2.0 * n * n.transpose() - Mat3::Identity(); }

bool is_rotation(const Mat3& R, double tol) {
  return R.allFinite() && (R.transpose() * R - Mat3::Identity()).norm() < tol &&
         std::abs(R.determinant() - 1.0) < tol;
}

TEST(LieAtPi, LogOfAnExactHalfTurnIsPiTimesTheAxisAndExpGivesItBack) {
  for (const Vec3& n : axes()) {
    const Mat3 R = rotation_by_pi(n);
    const Vec3 w = so3_log(R);
    ASSERT_TRUE(w.allFinite()) << "axis " << n.transpose();
    EXPECT_NEAR(w.norm(), kPi, 1e-12) << "axis " << n.transpose();
    // At θ = π, ω and −ω are the same rotation: either sign is correct.
    ASSERT_LT(std::min((w - kPi * n).norm(), (w + kPi * n).norm()), 1e-10)
        << "axis " << n.transpose() << ", log " << w.transpose();
    ASSERT_LT((so3_exp(w) - R).norm(), 1e-12) << "axis " << n.transpose();
  }
}

TEST(LieAtPi, ExpLogRoundTripWithin1e12OfPi) {
  for (const Vec3& n : axes()) {
    for (const double theta : {kPi, kPi - 1e-12, kPi + 1e-12, kPi - 1e-9, kPi + 1e-9,
                               std::nextafter(kPi, 0.0), std::nextafter(kPi, 4.0)}) {
      const Mat3 R = so3_exp(Vec3(theta * n));
      ASSERT_TRUE(is_rotation(R, 1e-14));
      const Vec3 w = so3_log(R);
      ASSERT_TRUE(w.allFinite()) << "θ = π + " << theta - kPi << ", axis " << n.transpose();
      EXPECT_LE(w.norm(), kPi + 1e-15);
      ASSERT_LT((so3_exp(w) - R).norm(), 1e-12)
          << "θ = π + " << theta - kPi << ", axis " << n.transpose() << ", log " << w.transpose();
      // Beyond π the log wraps to 2π − θ about −n.
      const Vec3 expected = theta <= kPi ? Vec3(theta * n) : Vec3(-(2 * kPi - theta) * n);
      ASSERT_LT(std::min((w - expected).norm(), (w + expected).norm()), 1e-8)
          << "θ = π + " << theta - kPi << ", axis " << n.transpose() << ", log " << w.transpose();
    }
  }
}

TEST(LieAtPi, Se3ExpLogRoundTripAtAHalfTurn) {
  std::mt19937 rng(testing::kSeed);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  for (const Vec3& n : axes()) {
    for (const double theta : {kPi, kPi - 1e-12, kPi + 1e-12}) {
      Vec6 v;
      v << u(rng), u(rng), u(rng), theta * n;
      const PoseMat T = se3_exp(v);
      ASSERT_TRUE(T.allFinite());
      const Vec6 v2 = se3_log(T);
      ASSERT_TRUE(v2.allFinite()) << "v = " << v.transpose();
      ASSERT_LT((se3_exp(v2) - T).norm(), 1e-10 * (1.0 + T.col(3).norm()))
          << "v = " << v.transpose() << ", log = " << v2.transpose();
    }
    // The exact half turn (not via exp) with a translation.
    PoseMat T;
    T << rotation_by_pi(n), Vec3(u(rng), u(rng), u(rng));
    const Vec6 v = se3_log(T);
    ASSERT_TRUE(v.allFinite()) << "axis " << n.transpose();
    ASSERT_LT((se3_exp(v) - T).norm(), 1e-10 * (1.0 + T.col(3).norm())) << "axis " << n.transpose();
  }
}

TEST(LieAtPi, LeftJacobianAndItsInverseStayInversesAtPi) {
  for (const Vec3& n : axes()) {
    for (const double theta : {kPi, kPi - 1e-12, kPi + 1e-12}) {
      const Vec3 w = theta * n;
      const Mat3 J = so3_left_jacobian(w);
      const Mat3 J_inv = so3_left_jacobian_inverse(w);
      ASSERT_TRUE(J.allFinite() && J_inv.allFinite()) << "w = " << w.transpose();
      ASSERT_LT((J * J_inv - Mat3::Identity()).norm(), 1e-10) << "w = " << w.transpose();
    }
  }
}

// --- quaternions of extreme norm

Quat unit_quat(int i) {
  std::mt19937 rng(testing::kSeed + i);
  std::normal_distribution<double> n(0.0, 1.0);
  Quat q(n(rng), n(rng), n(rng), n(rng));
  return q.normalized();
}

const double kExtremeScales[] = {1e-300, 1e300, 1e-200, 1e200, 1e-160, 1e160, 4e-308, 1e308};

TEST(ExtremeQuaternions, CheckedQuatPoseNormalizesNorm1e300And1em300) {
  for (int i = 0; i < 20; ++i) {
    const Quat q = unit_quat(i);
    const Quat expected = quat_canonical(q);
    for (const double scale : {1e-300, 1e300, 1e-200, 1e200}) {
      PoseQuat p;
      p << 1, 2, 3, scale * q;
      const PoseQuat c = checked_quat_pose(p);
      ASSERT_TRUE(c.allFinite()) << "scale " << scale << ", q " << q.transpose();
      ASSERT_LT((c.tail<4>() - expected).norm(), 1e-15)
          << "scale " << scale << ", q " << q.transpose() << " -> " << c.tail<4>().transpose();
    }
  }
}

// Finite entries whose norm exceeds DBL_MAX (|q| = 2·DBL_MAX): normalizing is well defined (it is
// the same rotation as q / 1e308), so checked_quat_pose must return it, or refuse with a message;
// it must never hand back a zero "unit" quaternion.
TEST(ExtremeQuaternions, CheckedQuatPoseWithEntriesNearDblMaxIsUnitOrRefused) {
  const double big = std::numeric_limits<double>::max();
  for (const Quat& q : {Quat(big, big, big, big), Quat(big, -big, 0, big), Quat(0, 0, big, -big)}) {
    PoseQuat p;
    p << 0, 0, 0, q;
    try {
      const PoseQuat c = checked_quat_pose(p);
      ASSERT_TRUE(c.allFinite()) << "q " << q.transpose();
      EXPECT_NEAR(c.tail<4>().norm(), 1.0, 1e-15)
          << "q " << q.transpose() << " -> " << c.tail<4>().transpose();
      EXPECT_LT((c.tail<4>() - quat_canonical(Quat(q / big).normalized())).norm(), 1e-15);
    } catch (const InvalidValueError& e) {
      SUCCEED() << e.what();
    }
  }
}

// A norm that underflows (subnormal entries) is reported as a zero quaternion, never as NaN.
TEST(ExtremeQuaternions, CheckedQuatPoseRefusesSubnormalAndZeroQuaternions) {
  const double tiny = std::numeric_limits<double>::denorm_min();
  for (const Quat& q : {Quat(0, 0, 0, 0), Quat(tiny, 0, 0, 0), Quat(0, 1e-310, -1e-310, 0)}) {
    PoseQuat p;
    p << 0, 0, 0, q;
    try {
      const PoseQuat c = checked_quat_pose(p);
      ASSERT_TRUE(c.allFinite()) << "q " << q.transpose();
      EXPECT_NEAR(c.tail<4>().norm(), 1.0, 1e-15) << "q " << q.transpose();
    } catch (const InvalidValueError& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr("zero"));
    }
  }
}

TEST(ExtremeQuaternions, CheckedQuatPoseRejectsNaNAndInf) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 7; ++k) {
    for (const double bad : {nan, inf, -inf}) {
      PoseQuat p;
      p << 1, 2, 3, 1, 0, 0, 0;
      p[k] = bad;
      EXPECT_THROW(checked_quat_pose(p), InvalidValueError) << "entry " << k << " = " << bad;
    }
  }
}

// quat_normalize is the hot path (costs normalize inside); at these norms |q|² over/underflows
// unless it is computed with a scaling, so this is where a naive q/sqrt(qᵀq) returns 0 or NaN.
TEST(ExtremeQuaternions, QuatNormalizeReturnsAUnitQuaternionAtNorm1e300And1em300) {
  for (int i = 0; i < 10; ++i) {
    const Quat q = unit_quat(i);
    for (const double scale : kExtremeScales) {
      const Quat n = quat_normalize(Quat(scale * q));
      ASSERT_TRUE(n.allFinite()) << "scale " << scale << ", q " << q.transpose();
      ASSERT_LT((n - q).norm(), 1e-15)
          << "scale " << scale << ", q " << q.transpose() << " -> " << n.transpose();
    }
  }
}

// --- YPR at gimbal lock

TEST(GimbalLock, RotationToYprAtPitchExactlyPlusMinusHalfPiReproducesTheRotation) {
  std::mt19937 rng(testing::kSeed);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  for (const double pitch : {kPi / 2, -kPi / 2}) {
    for (int i = 0; i < 50; ++i) {
      const double yaw = angle(rng), roll = angle(rng);
      const Mat3 R = ypr_to_rotation(yaw, pitch, roll);
      const Vec3 ypr = rotation_to_ypr(R);
      ASSERT_TRUE(ypr.allFinite()) << "yaw " << yaw << " pitch " << pitch << " roll " << roll;
      EXPECT_NEAR(ypr[1], pitch, 1e-7);
      ASSERT_LT((ypr_to_rotation(ypr[0], ypr[1], ypr[2]) - R).norm(), 1e-12)
          << "yaw " << yaw << " pitch " << pitch << " roll " << roll << " -> " << ypr.transpose();
    }
  }
}

TEST(GimbalLock, QuatYprRoundTripWithJacobiansStaysFiniteAtPitchPlusMinusHalfPi) {
  for (const double pitch :
       {kPi / 2, -kPi / 2, std::nextafter(kPi / 2, 0.0), std::nextafter(-kPi / 2, 0.0)}) {
    for (const double yaw : {0.0, 0.3, -2.0, kPi}) {
      PoseYPR p;
      p << 1, -2, 3, yaw, pitch, 0.7;
      MatT<double, 7, 6> J_q_ypr;
      const PoseQuat q = to_quat(p, &J_q_ypr);
      ASSERT_TRUE(q.allFinite() && J_q_ypr.allFinite()) << p.transpose();
      // (2.8) is smooth at gimbal lock: its Jacobian matches central differences there.
      const MatT<double, 7, 6> J_num = testing::central_diff<7, 6>(
          [](const Vec6& x) -> Vec7 { return to_quat(PoseYPR(x)); }, Vec6(p));
      EXPECT_LT((J_q_ypr - J_num).norm(), 1e-8) << p.transpose();
      MatT<double, 6, 7> J_ypr_q;
      const PoseYPR back = to_ypr(q, &J_ypr_q);
      ASSERT_TRUE(back.allFinite() && J_ypr_q.allFinite()) << p.transpose();
      EXPECT_LT((to_matrix(back) - to_matrix(p)).norm(), 1e-12)
          << p.transpose() << " -> " << back.transpose();
      EXPECT_NO_THROW(checked_ypr_pose(p));
    }
  }
}

// --- solves that start badly

const BalScene& ring_scene() {
  static const BalScene scene = testing::ring_scene(6, 60, 11);
  return scene;
}

// Points 0..k−1 mirrored through the centre of their first observer: behind that camera.
BalScene with_points_behind(int k) {
  BalScene s = ring_scene();
  for (int j = 0; j < k; ++j) {
    for (const BalObservation& o : s.observations) {
      if (o.point != j) continue;
      const Vec3 c = bal_camera_center(s.cameras[o.camera]);
      s.points[j] = c + (c - s.points[j]);
      break;
    }
  }
  return s;
}

int count_behind(const BalScene& s) {
  int behind = 0;
  for (const BalObservation& o : s.observations) {
    const BalCamera& c = s.cameras[o.camera];
    const double camera[6] = {c.angle_axis[0], c.angle_axis[1], c.angle_axis[2],
                              c.t[0],          c.t[1],          c.t[2]};
    if (bal_world_to_camera<double>(camera, s.points[o.point]).z() >= 0.0) ++behind;
  }
  return behind;
}

ceres::Solver::Options quick_options() {
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::SPARSE_SCHUR;
  options.max_num_iterations = 30;
  options.num_threads = 1;
  return options;
}

// Every parameterization: the solve either ends usable with a finite scene, or reports failure;
// to_scene() never holds NaN either way.
TEST(BadStarts, PointsBehindCamerasGiveADefinedOutcomeInEveryParameterization) {
  const BalScene start = with_points_behind(8);
  ASSERT_GE(count_behind(start), 8);
  for (const Parameterization param : kAllParameterizations) {
    BuildOptions build;
    build.parameterization = param;
    BaProblem problem(start, build);
    ceres::Solver::Options options = quick_options();
    problem.set_ordering(&options);
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem.problem(), &summary);
    const BalScene solved = problem.to_scene();
    SCOPED_TRACE(to_string(param) + ": " + summary.BriefReport());
    if (summary.IsSolutionUsable()) {
      EXPECT_TRUE(std::isfinite(summary.final_cost));
      EXPECT_LE(summary.final_cost, summary.initial_cost);
      EXPECT_NO_THROW(validate_scene(solved, "solved"));
      EXPECT_TRUE(std::isfinite(problem.rms_reprojection_error_px()));
    } else {
      EXPECT_EQ(summary.termination_type, ceres::FAILURE);
    }
  }
}

// A point on a camera's plane (P_z = 0) cannot be projected: Ceres reports FAILURE at the first
// evaluation; a residual of 1e300 px overflows the cost the same way. Neither is usable.
TEST(BadStarts, UnevaluableOrOverflowingCostIsAReportedFailure) {
  BalScene on_plane = ring_scene();
  // The point at the camera centre C = −R(−aa)·t, computed with the rotation the builder uses
  // (ceres/rotation.h), so that P_z = 0 exactly.
  const BalCamera& camera = on_plane.cameras[on_plane.observations[0].camera];
  const Vec3 minus_aa = -camera.angle_axis;
  Vec3 rt_t;
  ceres::AngleAxisRotatePoint(minus_aa.data(), camera.t.data(), rt_t.data());
  on_plane.points[on_plane.observations[0].point] = -rt_t;
  BalScene overflow = ring_scene();
  overflow.observations[3].uv = Vec2(1e300, -1e300);
  for (const BalScene* scene : {&on_plane, &overflow}) {
    BaProblem problem(*scene, BuildOptions{});
    ceres::Solver::Options options = quick_options();
    problem.set_ordering(&options);
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem.problem(), &summary);
    EXPECT_FALSE(summary.IsSolutionUsable()) << summary.BriefReport();
    EXPECT_EQ(summary.termination_type, ceres::FAILURE) << summary.BriefReport();
  }
}

#ifdef SE3BA_BA_SOLVE
class BadStartsBaSolve : public robustness::ScratchDirTest {
 protected:
  robustness::ChildResult solve(const BalScene& scene, std::vector<std::string> extra = {}) {
    write_bal(path("in.txt"), scene);
    std::vector<std::string> args = {SE3BA_BA_SOLVE,
                                     "--input=" + path("in.txt"),
                                     "--output=" + path("out.txt"),
                                     "--report=" + path("report.json"),
                                     "--trace=" + path("trace.csv"),
                                     "--progress=false",
                                     "--num_iterations=30"};
    args.insert(args.end(), extra.begin(), extra.end());
    return robustness::run_program(args);
  }
};

TEST_F(BadStartsBaSolve, PointsBehindCamerasSolveToFiniteOutputsOrAReportedFailure) {
  for (const std::string param : {"se3", "quat", "ypr", "angle_axis_autodiff"}) {
    const robustness::ChildResult r = solve(with_points_behind(8), {"--parameterization=" + param});
    ASSERT_THAT(r.exit_code, ::testing::AnyOf(0, 3)) << param << ": " << robustness::describe(r);
    if (r.exit_code == 0) {
      EXPECT_TRUE(robustness::complete_bal_file(path("out.txt"))) << param;
    } else {
      EXPECT_FALSE(robustness::fs::exists(path("out.txt"))) << param;
    }
    EXPECT_FALSE(robustness::has_non_finite_token(robustness::read_bytes(path("report.json"))));
    EXPECT_FALSE(robustness::has_non_finite_token(robustness::read_bytes(path("trace.csv"))));
    EXPECT_TRUE(robustness::no_temporaries(dir_));
    robustness::fs::remove(path("out.txt"));
  }
}

TEST_F(BadStartsBaSolve, OverflowingCostExitsThreeWithAMessageAndNoSolution) {
  BalScene overflow = ring_scene();
  overflow.observations[3].uv = Vec2(1e300, -1e300);
  const robustness::ChildResult r = solve(overflow);
  EXPECT_EQ(r.exit_code, 3) << robustness::describe(r);
  EXPECT_THAT(r.output, ::testing::HasSubstr("solver failed"));
  EXPECT_FALSE(robustness::fs::exists(path("out.txt")));
  EXPECT_FALSE(robustness::has_non_finite_token(robustness::read_bytes(path("report.json"))));
  EXPECT_TRUE(robustness::no_temporaries(dir_));
}
#endif

}  // namespace
}  // namespace se3ba
