#include "se3ba/problems/costs.h"

#include <Eigen/Geometry>  // cross()
#include <optional>

#include "se3ba/core/compose.h"
#include "se3ba/core/errors.h"
#include "se3ba/core/lie.h"
#include "se3ba/core/projection.h"
#include "se3ba/core/quaternion.h"

// The per-residual pieces below are small; GCC's inliner gave up on some of them once the
// translation unit held every cost (perf showed BalModel::project out of line), so force it.
#define SE3BA_HOT_INLINE inline __attribute__((always_inline))

namespace se3ba {
namespace {

template <int N>
using RowMat2 = Eigen::Matrix<double, 2, N, Eigen::RowMajor>;

// A 2×N row-major Jacobian inside a 2×kStride one (the joint camera block: pose columns, then
// intrinsics columns).
template <int N, int kStride>
using RowMap2 = Eigen::Map<RowMat2<N>, 0, Eigen::OuterStride<kStride>>;

// ---- camera models: uv, J_uv_pcam (2×3), J_uv_intrinsics (row-major buffer) -------------

// q = −P/P_z, r = 1 + k1·|q|² + k2·|q|⁴, uv = f·r·q.   [Agarwal10]
// duv/dq = f·(r·I + 2(k1 + 2k2·|q|²)·q·qᵀ);  dq/dP = −(1/P_z)·[I₂ | q].
struct BalModel {
  static constexpr int kSize = 3;
  template <int kStride>
  SE3BA_HOT_INLINE static bool project(const Vec3& p_cam, const double* k, Vec2* uv,
                                       Mat<2, 3>* J_uv_pcam, double* J_uv_k) {
    if (p_cam.z() == 0.0) return false;
    const double inv_z = 1.0 / p_cam.z();
    const Vec2 q(-p_cam.x() * inv_z, -p_cam.y() * inv_z);
    const double s = q.squaredNorm();
    const double r = 1.0 + s * (k[1] + k[2] * s);
    const double fr = k[0] * r;
    *uv = fr * q;
    if (J_uv_pcam != nullptr) {
      const Mat2 J_uv_q =
          fr * Mat2::Identity() + (2.0 * k[0] * (k[1] + 2.0 * k[2] * s)) * q * q.transpose();
      J_uv_pcam->leftCols<2>() = -inv_z * J_uv_q;
      J_uv_pcam->col(2) = -inv_z * (J_uv_q * q);
    }
    if (J_uv_k != nullptr) {
      RowMap2<3, kStride> J(J_uv_k);
      J.col(0) = r * q;
      J.col(1) = (k[0] * s) * q;
      J.col(2) = (k[0] * s * s) * q;
    }
    return true;
  }
};

// uv = [cx + fx·x/z, cy + fy·y/z] (A.2), J_uv_pcam (A.3);  J_uv_k = [x/z 0 1 0; 0 y/z 0 1].
struct PinholeModel {
  static constexpr int kSize = 4;
  template <int kStride>
  static bool project(const Vec3& p_cam, const double* k, Vec2* uv, Mat<2, 3>* J_uv_pcam,
                      double* J_uv_k) {
    if (p_cam.z() == 0.0) return false;
    *uv = project_pinhole(p_cam, PinholeIntrinsics{k[0], k[1], k[2], k[3]}, J_uv_pcam);
    if (J_uv_k != nullptr) {
      const double inv_z = 1.0 / p_cam.z();
      RowMap2<4, kStride> J(J_uv_k);
      J << p_cam.x() * inv_z, 0.0, 1.0, 0.0,  //
          0.0, p_cam.y() * inv_z, 0.0, 1.0;
    }
    return true;
  }
};

// ---- pose models: p_cam and the chain J_uv_pcam·J_pcam_{pose,point} ----------------------
// transform() computes p_cam (and what the Jacobians need when with_jacobians);
// jacobians<kStride>() writes J_uv_pose (2×ambient, row stride kStride) and J_uv_point (2×3),
// row-major; either may be null.

// Pose blocks whose Jacobians come from core (YPR, normalized quaternion).
template <typename PoseT, Convention C>
struct CorePose {
  static constexpr int kSize = PoseT::RowsAtCompileTime;
  Vec3 p_cam;
  Mat<3, kSize> J_pcam_pose;
  Mat3 J_pcam_point;

  void transform(const double* pose, const Vec3& p_world, bool with_jacobians) {
    const PoseT D = Eigen::Map<const PoseT>(pose);
    if constexpr (C == Convention::kWorldToCamera) {
      // D ⊕ p
      p_cam = compose_point(D, p_world, with_jacobians ? &J_pcam_pose : nullptr,
                            with_jacobians ? &J_pcam_point : nullptr);
    } else {
      // p ⊖ D
      p_cam = inverse_compose_point(p_world, D, with_jacobians ? &J_pcam_point : nullptr,
                                    with_jacobians ? &J_pcam_pose : nullptr);
    }
  }

  template <int kStride>
  void jacobians(const Mat<2, 3>& J_uv_pcam, double* J_uv_pose, double* J_uv_point) const {
    if (J_uv_pose != nullptr) RowMap2<kSize, kStride>{J_uv_pose} = J_uv_pcam * J_pcam_pose;
    if (J_uv_point != nullptr) Eigen::Map<RowMat2<3>>{J_uv_point} = J_uv_pcam * J_pcam_point;
  }
};

// vec([R|t]) storage, inline: p_cam = R·p + t or Rᵀ·(p − t); no trigonometry.
template <Convention C>
struct MatrixPose {
  static constexpr int kSize = 12;
  Vec3 p_cam;
  Mat3 R;
  Vec3 a;  // world-to-camera: p;  camera-pose: p − t

  void transform(const double* pose, const Vec3& p_world, bool /*with_jacobians*/) {
    R = Eigen::Map<const Mat3>(pose);
    const Eigen::Map<const Vec3> t(pose + 9);
    if constexpr (C == Convention::kWorldToCamera) {
      a = p_world;
      p_cam = R * a + t;
    } else {
      a = p_world - t;
      p_cam = R.transpose() * a;
    }
  }

  template <int kStride>
  void jacobians(const Mat<2, 3>& J_uv_pcam, double* J_uv_pose, double* J_uv_point) const {
    if constexpr (C == Convention::kWorldToCamera) {
      // (7.14): d(D⊕p)/d vec(D) = [p_x·I, p_y·I, p_z·I, I];  (7.13): d/dp = R
      if (J_uv_pose != nullptr) {
        RowMap2<12, kStride> J(J_uv_pose);
        for (int k = 0; k < 3; ++k) J.template block<2, 3>(0, 3 * k) = a[k] * J_uv_pcam;
        J.template block<2, 3>(0, 9) = J_uv_pcam;
      }
      if (J_uv_point != nullptr) Eigen::Map<RowMat2<3>>{J_uv_point} = J_uv_pcam * R;
    } else {
      // (7.18): d(p⊖D)/d vec(D) = [I ⊗ (p − t)ᵀ | −Rᵀ];  (7.16): d/dp = Rᵀ
      const Mat<2, 3> J_uv_p = J_uv_pcam * R.transpose();
      if (J_uv_pose != nullptr) {
        RowMap2<12, kStride> J(J_uv_pose);
        for (int k = 0; k < 3; ++k)
          J.template block<2, 3>(0, 3 * k) = J_uv_pcam.col(k) * a.transpose();
        J.template block<2, 3>(0, 9) = -J_uv_p;
      }
      if (J_uv_point != nullptr) Eigen::Map<RowMat2<3>>{J_uv_point} = J_uv_p;
    }
  }
};

// [t; q] with q unit (kept so by the manifold): R(q) is the quadratic form (2.19), not
// normalized, so d(R(q)·a)/dq is (3.9) and d(R(q)ᵀ·a)/dq is (4.5) without the (1.7) factor.
template <Convention C>
struct UnitQuatPose {
  static constexpr int kSize = 7;
  Vec3 p_cam;
  Mat3 R;
  Mat<3, 4> J_pcam_q;

  void transform(const double* pose, const Vec3& p_world, bool with_jacobians) {
    const Eigen::Map<const Vec3> t(pose);
    const Quat q(pose[3], pose[4], pose[5], pose[6]);
    R = quat_to_rotation(q);
    if constexpr (C == Convention::kWorldToCamera) {
      p_cam = R * p_world + t;
      if (with_jacobians) J_pcam_q = quat_rotate_jacobian(q, p_world);
    } else {
      const Vec3 a = p_world - t;
      p_cam = R.transpose() * a;
      if (with_jacobians) J_pcam_q = quat_rotate_inverse_jacobian(q, a);
    }
  }

  template <int kStride>
  void jacobians(const Mat<2, 3>& J_uv_pcam, double* J_uv_pose, double* J_uv_point) const {
    const Mat<2, 3> J_uv_p = C == Convention::kWorldToCamera ? Mat<2, 3>(J_uv_pcam * R)
                                                             : Mat<2, 3>(J_uv_pcam * R.transpose());
    if (J_uv_pose != nullptr) {
      RowMap2<7, kStride> J(J_uv_pose);
      J.template leftCols<3>() =
          C == Convention::kWorldToCamera ? Mat<2, 3>(J_uv_pcam) : Mat<2, 3>(-J_uv_p);
      J.template rightCols<4>() = J_uv_pcam * J_pcam_q;
    }
    if (J_uv_point != nullptr) Eigen::Map<RowMat2<3>>{J_uv_point} = J_uv_p;
  }
};

// se3_chart: ξ = [ρ; ω] around an anchor (chart.h); D(ξ) and J_l(ω) from the camera's cached
// ChartPoint when current, else computed here (no trigonometry on the cached path).
template <Convention C>
struct ChartPose {
  static constexpr int kSize = 6;
  const PoseMat* anchor = nullptr;
  const ChartPoint* cached = nullptr;
  std::optional<ChartPoint> local;  // computed here when `cached` is not current
  const ChartPoint* c = nullptr;
  Vec3 p_cam;
  Vec3 b;  // world-to-camera: p_cam − ρ = Exp(ω)·(A ⊕ p);  camera-pose: p − ρ

  SE3BA_HOT_INLINE void transform(const double* xi, const Vec3& p_world, bool /*with_jacobians*/) {
    c = cached;
    if (c == nullptr || !c->at(xi)) {
      local = chart_point(*anchor, xi);
      c = &*local;
    }
    const Eigen::Map<const Vec3> rho(xi);
    if constexpr (C == Convention::kWorldToCamera) {
      p_cam = c->R * p_world + c->t;
      b = p_cam - rho;
    } else {
      b = p_world - rho;
      p_cam = c->R.transpose() * (p_world - c->t);
    }
  }

  template <int kStride>
  SE3BA_HOT_INLINE void jacobians(const Mat<2, 3>& J_uv_pcam, double* J_uv_pose,
                                  double* J_uv_point) const {
    if constexpr (C == Convention::kWorldToCamera) {
      // (10.18) chained with (chart′): J_pcam_ξ = [I | −[p_cam − ρ]×·J_l(ω)];  d/dp = R
      if (J_uv_pose != nullptr) {
        RowMap2<6, kStride> J(J_uv_pose);
        J.template leftCols<3>() = J_uv_pcam;
        J.template rightCols<3>() = -(J_uv_pcam * hat(b)) * c->J_l;
      }
      if (J_uv_point != nullptr) Eigen::Map<RowMat2<3>>{J_uv_point} = J_uv_pcam * c->R;
    } else {
      // (10.20) chained with (chart′): J_pcam_ξ = [−Rᵀ | Rᵀ·[p − ρ]×·J_l(ω)];  d/dp = Rᵀ
      const Mat<2, 3> J_uv_p = J_uv_pcam * c->R.transpose();
      if (J_uv_pose != nullptr) {
        RowMap2<6, kStride> J(J_uv_pose);
        J.template leftCols<3>() = -J_uv_p;
        J.template rightCols<3>() = (J_uv_p * hat(b)) * c->J_l;
      }
      if (J_uv_point != nullptr) Eigen::Map<RowMat2<3>>{J_uv_point} = J_uv_p;
    }
  }
};

// r = h(p_cam(pose, point), intrinsics) − observed, with the requested Jacobians. kSplit:
// parameters = {pose, intrinsics, point}; kJoint: {[pose | intrinsics], point}, and the camera
// Jacobian is [J_uv_pose | J_uv_intrinsics] (row stride pose + intrinsics size).
template <class Pose, class Camera, CameraBlock B>
bool evaluate_reprojection(const Vec2& observed, double const* const* parameters, double* residuals,
                           double** jacobians, Pose& pose) {
  constexpr bool kJoint = B == CameraBlock::kJoint;
  constexpr int kCameraSize = Pose::kSize + Camera::kSize;
  constexpr int kPoseStride = kJoint ? kCameraSize : Pose::kSize;
  constexpr int kIntrinsicsStride = kJoint ? kCameraSize : Camera::kSize;
  const double* pose_params = parameters[0];
  const double* intrinsics = kJoint ? parameters[0] + Pose::kSize : parameters[1];
  const double* point = parameters[kJoint ? 1 : 2];
  double* J_uv_pose = jacobians != nullptr ? jacobians[0] : nullptr;
  double* J_uv_k = nullptr;
  if (jacobians != nullptr) {
    if constexpr (kJoint) {
      J_uv_k = J_uv_pose != nullptr ? J_uv_pose + Pose::kSize : nullptr;
    } else {
      J_uv_k = jacobians[1];
    }
  }
  double* J_uv_point = jacobians != nullptr ? jacobians[kJoint ? 1 : 2] : nullptr;
  const bool chain = J_uv_pose != nullptr || J_uv_point != nullptr;

  pose.transform(pose_params, Vec3(point[0], point[1], point[2]), chain);
  Vec2 uv;
  Mat<2, 3> J_uv_pcam;
  if (!Camera::template project<kIntrinsicsStride>(pose.p_cam, intrinsics, &uv,
                                                   chain ? &J_uv_pcam : nullptr, J_uv_k)) {
    return false;
  }
  residuals[0] = uv[0] - observed[0];
  residuals[1] = uv[1] - observed[1];
  if (chain) pose.template jacobians<kPoseStride>(J_uv_pcam, J_uv_pose, J_uv_point);
  return true;
}

// The same with a default-constructed pose model (all but se3_chart's, which carries pointers).
template <class Pose, class Camera, CameraBlock B>
bool evaluate_reprojection(const Vec2& observed, double const* const* parameters, double* residuals,
                           double** jacobians) {
  Pose pose;
  return evaluate_reprojection<Pose, Camera, B>(observed, parameters, residuals, jacobians, pose);
}

}  // namespace

template <Convention C, CameraBlock B>
bool BalYPRCost<C, B>::Evaluate(double const* const* parameters, double* residuals,
                                double** jacobians) const {
  return evaluate_reprojection<CorePose<PoseYPR, C>, BalModel, B>(this->observed_, parameters,
                                                                  residuals, jacobians);
}

template <Convention C, CameraBlock B>
bool BalQuatCost<C, B>::Evaluate(double const* const* parameters, double* residuals,
                                 double** jacobians) const {
  return evaluate_reprojection<CorePose<PoseQuat, C>, BalModel, B>(this->observed_, parameters,
                                                                   residuals, jacobians);
}

template <Convention C, CameraBlock B>
bool BalSE3Cost<C, B>::Evaluate(double const* const* parameters, double* residuals,
                                double** jacobians) const {
  return evaluate_reprojection<MatrixPose<C>, BalModel, B>(this->observed_, parameters, residuals,
                                                           jacobians);
}

template <Convention C, CameraBlock B>
bool BalSE3QuatCost<C, B>::Evaluate(double const* const* parameters, double* residuals,
                                    double** jacobians) const {
  return evaluate_reprojection<UnitQuatPose<C>, BalModel, B>(this->observed_, parameters, residuals,
                                                             jacobians);
}

template <Convention C, CameraBlock B>
bool PinholeSE3Cost<C, B>::Evaluate(double const* const* parameters, double* residuals,
                                    double** jacobians) const {
  return evaluate_reprojection<MatrixPose<C>, PinholeModel, B>(this->observed_, parameters,
                                                               residuals, jacobians);
}

template <Convention C, CameraModel M, CameraBlock B>
bool SE3ChartCost<C, M, B>::Evaluate(double const* const* parameters, double* residuals,
                                     double** jacobians) const {
  using Camera = std::conditional_t<M == CameraModel::kPinhole, PinholeModel, BalModel>;
  ChartPose<C> pose;
  pose.anchor = anchor_;
  pose.cached = cached_;
  return evaluate_reprojection<ChartPose<C>, Camera, B>(this->observed_, parameters, residuals,
                                                        jacobians, pose);
}

template class SE3ChartCost<Convention::kWorldToCamera, CameraModel::kBal, CameraBlock::kSplit>;
template class SE3ChartCost<Convention::kWorldToCamera, CameraModel::kBal, CameraBlock::kJoint>;
template class SE3ChartCost<Convention::kCameraPose, CameraModel::kBal, CameraBlock::kSplit>;
template class SE3ChartCost<Convention::kCameraPose, CameraModel::kBal, CameraBlock::kJoint>;
template class SE3ChartCost<Convention::kWorldToCamera, CameraModel::kPinhole, CameraBlock::kSplit>;
template class SE3ChartCost<Convention::kWorldToCamera, CameraModel::kPinhole, CameraBlock::kJoint>;
template class SE3ChartCost<Convention::kCameraPose, CameraModel::kPinhole, CameraBlock::kSplit>;
template class SE3ChartCost<Convention::kCameraPose, CameraModel::kPinhole, CameraBlock::kJoint>;
template class BalYPRCost<Convention::kWorldToCamera, CameraBlock::kSplit>;
template class BalYPRCost<Convention::kWorldToCamera, CameraBlock::kJoint>;
template class BalYPRCost<Convention::kCameraPose, CameraBlock::kSplit>;
template class BalYPRCost<Convention::kCameraPose, CameraBlock::kJoint>;
template class BalQuatCost<Convention::kWorldToCamera, CameraBlock::kSplit>;
template class BalQuatCost<Convention::kWorldToCamera, CameraBlock::kJoint>;
template class BalQuatCost<Convention::kCameraPose, CameraBlock::kSplit>;
template class BalQuatCost<Convention::kCameraPose, CameraBlock::kJoint>;
template class BalSE3Cost<Convention::kWorldToCamera, CameraBlock::kSplit>;
template class BalSE3Cost<Convention::kWorldToCamera, CameraBlock::kJoint>;
template class BalSE3Cost<Convention::kCameraPose, CameraBlock::kSplit>;
template class BalSE3Cost<Convention::kCameraPose, CameraBlock::kJoint>;
template class BalSE3QuatCost<Convention::kWorldToCamera, CameraBlock::kSplit>;
template class BalSE3QuatCost<Convention::kWorldToCamera, CameraBlock::kJoint>;
template class BalSE3QuatCost<Convention::kCameraPose, CameraBlock::kSplit>;
template class BalSE3QuatCost<Convention::kCameraPose, CameraBlock::kJoint>;
template class PinholeSE3Cost<Convention::kWorldToCamera, CameraBlock::kSplit>;
template class PinholeSE3Cost<Convention::kWorldToCamera, CameraBlock::kJoint>;
template class PinholeSE3Cost<Convention::kCameraPose, CameraBlock::kSplit>;
template class PinholeSE3Cost<Convention::kCameraPose, CameraBlock::kJoint>;

namespace {

template <Convention C, CameraBlock B>
std::unique_ptr<ceres::CostFunction> make_cost(Parameterization parameterization,
                                               CameraModel camera_model, const Vec2& observed) {
  if (parameterization == Parameterization::kSE3Chart) {
    if (camera_model == CameraModel::kPinhole) {
      return std::make_unique<SE3ChartCost<C, CameraModel::kPinhole, B>>(observed);
    }
    return std::make_unique<SE3ChartCost<C, CameraModel::kBal, B>>(observed);
  }
  const bool matrix_storage = parameterization == Parameterization::kSE3 ||
                              parameterization == Parameterization::kSE3Decoupled;
  if (camera_model == CameraModel::kPinhole) {
    if (!matrix_storage) {
      throw InvalidValueError(
          "the pinhole camera model is implemented for the se3 and "
          "se3_decoupled parameterizations only, not " +
          to_string(parameterization));
    }
    return std::make_unique<PinholeSE3Cost<C, B>>(observed);
  }
  switch (parameterization) {
    case Parameterization::kSE3:
    case Parameterization::kSE3Decoupled:
      return std::make_unique<BalSE3Cost<C, B>>(observed);
    case Parameterization::kSE3Quat:
      return std::make_unique<BalSE3QuatCost<C, B>>(observed);
    case Parameterization::kQuat:
    case Parameterization::kQuatManifold:
      return std::make_unique<BalQuatCost<C, B>>(observed);
    case Parameterization::kYPR:
      return std::make_unique<BalYPRCost<C, B>>(observed);
    case Parameterization::kAngleAxisAutodiff:
      return make_angle_axis_autodiff_cost(C, B, observed);
    case Parameterization::kSE3Chart:
      break;  // above
  }
  throw InvalidValueError("unknown parameterization");
}

template <Convention C>
std::unique_ptr<ceres::CostFunction> make_cost(Parameterization parameterization,
                                               CameraModel camera_model, const Vec2& observed,
                                               CameraBlock camera_block) {
  return camera_block == CameraBlock::kJoint
             ? make_cost<C, CameraBlock::kJoint>(parameterization, camera_model, observed)
             : make_cost<C, CameraBlock::kSplit>(parameterization, camera_model, observed);
}

}  // namespace

std::unique_ptr<ceres::CostFunction> make_reprojection_cost(Parameterization parameterization,
                                                            Convention convention,
                                                            CameraModel camera_model,
                                                            const Vec2& observed,
                                                            CameraBlock camera_block) {
  return convention == Convention::kWorldToCamera
             ? make_cost<Convention::kWorldToCamera>(parameterization, camera_model, observed,
                                                     camera_block)
             : make_cost<Convention::kCameraPose>(parameterization, camera_model, observed,
                                                  camera_block);
}

namespace {

template <Convention C, CameraBlock B>
std::unique_ptr<ceres::CostFunction> make_chart_cost(CameraModel camera_model, const Vec2& observed,
                                                     const PoseMat* anchor,
                                                     const ChartPoint* cached) {
  if (camera_model == CameraModel::kPinhole) {
    return std::make_unique<SE3ChartCost<C, CameraModel::kPinhole, B>>(observed, anchor, cached);
  }
  return std::make_unique<SE3ChartCost<C, CameraModel::kBal, B>>(observed, anchor, cached);
}

template <Convention C>
std::unique_ptr<ceres::CostFunction> make_chart_cost(CameraModel camera_model, const Vec2& observed,
                                                     CameraBlock camera_block,
                                                     const PoseMat* anchor,
                                                     const ChartPoint* cached) {
  return camera_block == CameraBlock::kJoint
             ? make_chart_cost<C, CameraBlock::kJoint>(camera_model, observed, anchor, cached)
             : make_chart_cost<C, CameraBlock::kSplit>(camera_model, observed, anchor, cached);
}

}  // namespace

std::unique_ptr<ceres::CostFunction> make_chart_reprojection_cost(
    Convention convention, CameraModel camera_model, const Vec2& observed, CameraBlock camera_block,
    const PoseMat* anchor, const ChartPoint* cached) {
  return convention == Convention::kWorldToCamera
             ? make_chart_cost<Convention::kWorldToCamera>(camera_model, observed, camera_block,
                                                           anchor, cached)
             : make_chart_cost<Convention::kCameraPose>(camera_model, observed, camera_block,
                                                        anchor, cached);
}

}  // namespace se3ba
