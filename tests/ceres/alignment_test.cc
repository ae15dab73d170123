// End-to-end use of the SE(3) manifolds in a ceres::Problem: a point-set alignment
// min_T Σ|T⊕pᵢ − qᵢ|² solved from a 90° initial rotation error with every storage and update side,
// with autodiff costs on the ambient parameters and an analytic cost (7.14) on the 12-storage.
#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <memory>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "common/numeric_diff.h"
#include "common/solver.h"
#include "se3ba/ceres/manifolds.h"
#include "se3ba/core/matrix_ops.h"
#include "se3ba/core/quaternion.h"

namespace se3ba {
namespace {

using testing::kSeed;
using testing::random_quat;
using testing::random_vec3;

constexpr double kPi = 3.14159265358979323846;

// r = T⊕p − q with T read from the ambient storage (any layout), by autodiff.
struct AlignmentResidual {
  AlignmentResidual(std::string storage, const Vec3& p, const Vec3& q)
      : storage_(std::move(storage)), p_(p), q_(q) {}

  template <typename T>
  bool operator()(const T* x, T* residual) const {
    const Vec3T<T> p = p_.cast<T>();
    Vec3T<T> out;
    if (storage_ == "quat") {  // [x y z qr qx qy qz]; Ceres' quaternion order is [w x y z] too
      ceres::QuaternionRotatePoint(x + 3, p.data(), out.data());
      out += Eigen::Map<const Vec3T<T>>(x);
    } else if (storage_ == "eigen_quat") {  // [x y z qx qy qz qw]
      const Eigen::Map<const Eigen::Quaternion<T>> q(x + 3);
      out = q.normalized() * p + Eigen::Map<const Vec3T<T>>(x);
    } else {  // vec([R | t])
      out = compose_point(Eigen::Map<const PoseMatT<T>>(x).eval(), p);
    }
    Eigen::Map<Vec3T<T>> r(residual);
    r = out - q_.cast<T>();
    return true;
  }

  std::string storage_;
  Vec3 p_, q_;
};

// The same residual on vec([R | t]) with the analytic Jacobian ([pᵀ 1] ⊗ I₃)   [Blanco10, (7.14)]
class AnalyticAlignmentCost final : public ceres::SizedCostFunction<3, 12> {
 public:
  AnalyticAlignmentCost(const Vec3& p, const Vec3& q) : p_(p), q_(q) {}
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const PoseMat m = Eigen::Map<const PoseMat>(parameters[0]);
    Mat<3, 12> J_out_m;
    const Vec3 out = compose_point(m, p_, &J_out_m);
    Eigen::Map<Vec3> r(residuals);
    r = out - q_;
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, 3, 12, Eigen::RowMajor>> J_r_x(jacobians[0]);
      J_r_x = J_out_m;
    }
    return true;
  }

 private:
  Vec3 p_, q_;
};

Eigen::VectorXd to_storage(const std::string& storage, const Quat& q, const Vec3& t) {
  if (storage == "quat") return (Eigen::VectorXd(7) << t, q).finished();
  if (storage == "eigen_quat") return (Eigen::VectorXd(7) << t, q[1], q[2], q[3], q[0]).finished();
  PoseMat m;
  m << quat_to_rotation(q), t;
  return vec(m);
}

PoseMat to_pose(const std::string& storage, const Eigen::VectorXd& x) {
  PoseMat m;
  if (storage == "quat") {
    m << quat_to_rotation(quat_normalize(Quat(x.segment<4>(3)))), x.head<3>();
  } else if (storage == "eigen_quat") {
    m << quat_to_rotation(quat_normalize(Quat(x[6], x[3], x[4], x[5]))), x.head<3>();
  } else {
    m = Eigen::Map<const PoseMat>(x.data());
  }
  return m;
}

using AlignmentParam = std::tuple<std::string, UpdateSide, bool /*analytic*/>;

class AlignmentTest : public ::testing::TestWithParam<AlignmentParam> {};

TEST_P(AlignmentTest, ConvergesToExactPoseFrom90DegreeError) {
  const auto& [storage, side, analytic] = GetParam();
  std::mt19937 rng(kSeed);
  for (int trial = 0; trial < 5; ++trial) {
    // Ground truth and 30 exact correspondences q = T*⊕p.
    const Quat q_true = random_quat(rng);
    const Vec3 t_true = random_vec3(rng, 5.0);
    PoseMat T_true;
    T_true << quat_to_rotation(q_true), t_true;
    std::vector<Vec3> p(30), q(30);
    for (int i = 0; i < 30; ++i) {
      p[i] = random_vec3(rng, 3.0);
      q[i] = compose_point(T_true, p[i]);
    }
    // Start 90° off about a random axis (negated quaternion on odd trials), 2 units off in t.
    const Vec3 axis = random_vec3(rng).normalized();
    const Quat q_err(std::cos(kPi / 4), std::sin(kPi / 4) * axis[0], std::sin(kPi / 4) * axis[1],
                     std::sin(kPi / 4) * axis[2]);
    Quat q0 = quat_multiply(q_err, q_true);
    if (trial % 2 == 1) q0 = -q0;
    Eigen::VectorXd x = to_storage(storage, q0, t_true + 2.0 * random_vec3(rng).normalized());

    ceres::Problem problem;
    for (int i = 0; i < 30; ++i) {
      ceres::CostFunction* cost = nullptr;
      if (analytic) {
        cost = new AnalyticAlignmentCost(p[i], q[i]);
      } else if (x.size() == 7) {
        cost = new ceres::AutoDiffCostFunction<AlignmentResidual, 3, 7>(
            new AlignmentResidual(storage, p[i], q[i]));
      } else {
        cost = new ceres::AutoDiffCostFunction<AlignmentResidual, 3, 12>(
            new AlignmentResidual(storage, p[i], q[i]));
      }
      problem.AddResidualBlock(cost, nullptr, x.data());
    }
    problem.SetManifold(x.data(), make_se3_manifold(storage, side).release());

    const ceres::Solver::Options options =
        testing::tight_solver_options(ceres::DENSE_QR, 100, 1e-16, 1e-16, 1e-16);
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);

    const PoseMat T_est = to_pose(storage, x);
    ASSERT_TRUE(summary.IsSolutionUsable()) << summary.FullReport();
    ASSERT_LT((T_est - T_true).cwiseAbs().maxCoeff(), 1e-9) << "trial " << trial << "\nestimate\n"
                                                            << T_est << "\ntruth\n"
                                                            << T_true << "\n"
                                                            << summary.BriefReport();
    ASSERT_LT(summary.final_cost, 1e-18) << summary.BriefReport();
    // The stored pose is still a valid SE(3) element.
    const Mat3 R = T_est.leftCols<3>();
    if (x.size() == 7) {
      ASSERT_NEAR(x.tail<4>().norm(), 1.0, 1e-12);
    } else {
      ASSERT_LT((R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff(), 1e-12);
    }
  }
}

std::string param_name(const ::testing::TestParamInfo<AlignmentParam>& info) {
  return std::get<0>(info.param) +
         (std::get<1>(info.param) == UpdateSide::kLeft ? "_left" : "_right") +
         (std::get<2>(info.param) ? "_analytic" : "_autodiff");
}

INSTANTIATE_TEST_SUITE_P(EveryManifold, AlignmentTest,
                         ::testing::Values(AlignmentParam{"matrix", UpdateSide::kLeft, false},
                                           AlignmentParam{"matrix", UpdateSide::kRight, false},
                                           AlignmentParam{"matrix", UpdateSide::kLeft, true},
                                           AlignmentParam{"matrix", UpdateSide::kRight, true},
                                           AlignmentParam{"quat", UpdateSide::kLeft, false},
                                           AlignmentParam{"quat", UpdateSide::kRight, false},
                                           AlignmentParam{"eigen_quat", UpdateSide::kLeft, false},
                                           AlignmentParam{"eigen_quat", UpdateSide::kRight, false},
                                           AlignmentParam{"decoupled", UpdateSide::kLeft, false},
                                           AlignmentParam{"decoupled", UpdateSide::kRight, false},
                                           AlignmentParam{"decoupled", UpdateSide::kLeft, true}),
                         param_name);

}  // namespace
}  // namespace se3ba
