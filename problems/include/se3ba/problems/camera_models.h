// Camera models: uv = π(p_cam; params) of a point already in the camera frame, one struct per
// model, and the runtime table of them. A reprojection cost is a pose model (p_cam from pose and
// point) composed with one of these.
//
// The camera-model concept. Every XCameraModel below holds:
//   kModel                 its CameraModel value
//   kNumParams             number of intrinsic parameters
//   kName                  se3ba's name (flags, files): "bal", "pinhole", "simple_radial", ...
//   kColmapId, kColmapName COLMAP's model id and name; -1 and nullptr when COLMAP has none
//   kParamNames            parameter names in storage order (COLMAP's order and names)
//   kFocal, kPrincipalPoint, kExtra
//                          indices of the focal length(s), the principal point and the
//                          distortion ("extra params" in COLMAP); together a partition of params
//   project<T>(p_cam, params, &uv)
//                          forward, templated so Ceres Jets flow through (the autodiff oracle)
//   project<kStride>(p_cam, params, &uv, J_uv_pcam, J_uv_params)
//                          analytic: uv, J_uv_pcam (2×3) and J_uv_params (row-major
//                          2×kNumParams inside a buffer of row stride kStride ≥ kNumParams, whose
//                          other columns are left untouched); either Jacobian may be null
// Both project()s return false, writing nothing, when P_z == 0, and the division models and EUCM
// also where their formula has no image of the point.
//
// BAL looks down −z (q = −P/P_z) [Agarwal10]; every other model looks down +z [Blanco10, Fig. A.1].
// The COLMAP models are those of COLMAP's camera models (src/base/camera_models.h in COLMAP 3.8,
// "Camera Models" in its docs): normalized (u, v) = (X/Z, Y/Z), plus the distortion (du, dv), then
// x = f_x·(u + du) + c_x, y = f_y·(v + dv) + c_y. With r² = u² + v²:
//   SIMPLE_PINHOLE (0) [f, cx, cy]                      du = dv = 0, f_x = f_y = f
//   PINHOLE        (1) [fx, fy, cx, cy]                 du = dv = 0
//   SIMPLE_RADIAL  (2) [f, cx, cy, k]                   (du, dv) = (u, v)·k·r²
//   RADIAL         (3) [f, cx, cy, k1, k2]              (du, dv) = (u, v)·(k1·r² + k2·r⁴)
//   OPENCV         (4) [fx, fy, cx, cy, k1, k2, p1, p2]
//       du = u·(k1·r² + k2·r⁴) + 2·p1·u·v + p2·(r² + 2u²)
//       dv = v·(k1·r² + k2·r⁴) + 2·p2·u·v + p1·(r² + 2v²)
//   OPENCV_FISHEYE (5) [fx, fy, cx, cy, k1, k2, k3, k4]
//       with r = √(u² + v²) > ε (DBL_EPSILON), θ = atan(r),
//       θ_d = θ·(1 + k1·θ² + k2·θ⁴ + k3·θ⁶ + k4·θ⁸): (du, dv) = (u, v)·(θ_d / r − 1); else 0
//   FULL_OPENCV    (6) [fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, k5, k6]
//       with ρ = (1 + k1·r² + k2·r⁴ + k3·r⁶) / (1 + k4·r² + k5·r⁴ + k6·r⁶):
//       du = u·ρ + 2·p1·u·v + p2·(r² + 2u²) − u,  dv = v·ρ + 2·p2·u·v + p1·(r² + 2v²) − v
//   FOV            (7) [fx, fy, cx, cy, omega]
//       (u + du, v + dv) = (u, v)·atan(2r·tan(ω/2)) / (r·ω), with COLMAP's series near ω = 0, r = 0
//   SIMPLE_RADIAL_FISHEYE (8) [f, cx, cy, k], RADIAL_FISHEYE (9) [f, cx, cy, k1, k2]
//       OPENCV_FISHEYE's θ_d with k1 (and k2) only, f_x = f_y = f
//   THIN_PRISM_FISHEYE (10) [fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, sx1, sy1]
//       OPENCV's distortion with k1..k4 on r²..r⁸ and a thin prism (sx1, sy1)·r², applied to
//       (u, v)·θ / r instead of (u, v)
// and the models later COLMAP versions add (src/colmap/sensor/models.h):
//   RAD_TAN_THIN_PRISM_FISHEYE (11) [fx, fy, cx, cy, k0..k5, p0, p1, s0..s3]
//       Fisheye624: a θ-polynomial on (u, v)·θ / r, then tangential and thin-prism terms
//   SIMPLE_DIVISION (12) [f, cx, cy, k], DIVISION (13) [fx, fy, cx, cy, k]
//       (u + du, v + dv) = (u, v)·2 / (1 + √(1 − 4k·r²))
//   SIMPLE_FISHEYE (14) [f, cx, cy], FISHEYE (15) [fx, fy, cx, cy]
//       the equidistant (u + du, v + dv) = (u, v)·θ / r alone
//   EUCM (16) [fx, fy, cx, cy, alpha, beta]
//       (u + du, v + dv) = (u, v) / (α·√(β·r² + 1) + 1 − α)
// COLMAP's EQUIRECTANGULAR (17) is no projection of this kind; se3ba does not solve it.
// Analytic Jacobians by the chain rule J_uv_pcam = J_uv_q·J_q_pcam, J_q_pcam = (1/Z)·[I₂ | −q]
// with q = (u, v).
#pragma once

#include <ceres/rotation.h>

#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "se3ba/core/projection.h"
#include "se3ba/core/types.h"

namespace se3ba {

// Every camera model se3ba supports, in the order of camera_model_infos().
enum class CameraModel {
  kBal,
  kPinhole,
  kSimplePinhole,
  kSimpleRadial,
  kRadial,
  kOpenCV,
  kOpenCVFisheye,
  kFullOpenCV,
  kFov,
  kSimpleRadialFisheye,
  kRadialFisheye,
  kThinPrismFisheye,
  kRadTanThinPrismFisheye,
  kSimpleDivision,
  kDivision,
  kSimpleFisheye,
  kFisheye,
  kEucm
};

// BAL projection of a point already in the camera frame:
//   q = −P/P_z,  r = 1 + k1·|q|² + k2·|q|⁴,  uv = f·r·q.   [Agarwal10, BAL format]
// intrinsics = [f, k1, k2]. Precondition: P_z != 0 (points behind the camera have P_z > 0).
template <typename T>
Eigen::Matrix<T, 2, 1> bal_project_camera_point(const Vec3T<T>& p_cam, const T* intrinsics) {
  const T qx = -p_cam.x() / p_cam.z();
  const T qy = -p_cam.y() / p_cam.z();
  const T r2 = qx * qx + qy * qy;
  const T distortion = T(1.0) + r2 * (intrinsics[1] + intrinsics[2] * r2);
  const T scale = intrinsics[0] * distortion;
  return Eigen::Matrix<T, 2, 1>(scale * qx, scale * qy);
}

// BAL world-to-camera transform P = R(angle_axis)·X + t, with camera = [aa(3), t(3)].
template <typename T>
Vec3T<T> bal_world_to_camera(const T* camera, const Vec3T<T>& p_world) {
  Vec3T<T> p_cam;
  ceres::AngleAxisRotatePoint(camera, p_world.data(), p_cam.data());
  return p_cam + Eigen::Map<const Vec3T<T>>(camera + 3);
}

namespace detail {

// A row-major 2×N Jacobian inside a buffer of row stride kStride.
template <int N, int kStride>
using CameraJacobianMap =
    Eigen::Map<Eigen::Matrix<double, 2, N, Eigen::RowMajor>, 0, Eigen::OuterStride<kStride>>;

// Adds d t/dq of OPENCV's tangential terms t(q) = (2p1·uv + p2·(r² + 2u²), 2p2·uv + p1·(r² + 2v²)):
// 2·[p1·v + 3p2·u, p1·u + p2·v; p1·u + p2·v, p2·u + 3p1·v].
inline void add_tangential_jacobian(double p1, double p2, const Vec2& q, Mat2* J) {
  const double off = 2.0 * (p1 * q.x() + p2 * q.y());
  (*J)(0, 0) += 2.0 * (p1 * q.y() + 3.0 * p2 * q.x());
  (*J)(0, 1) += off;
  (*J)(1, 0) += off;
  (*J)(1, 1) += 2.0 * (p2 * q.x() + 3.0 * p1 * q.y());
}

// J_uv_pcam = J_uv_q·(1/Z)·[I₂ | −q] for q = (X/Z, Y/Z).
inline void chain_normalized(const Mat2& J_uv_q, const Vec2& q, double inv_z,
                             Mat<2, 3>* J_uv_pcam) {
  J_uv_pcam->leftCols<2>() = inv_z * J_uv_q;
  J_uv_pcam->col(2) = -inv_z * (J_uv_q * q);
}

// The θ-polynomial fisheye of COLMAP's SIMPLE_RADIAL_FISHEYE, RADIAL_FISHEYE and OPENCV_FISHEYE
// (with N = 0 the equidistant warp of THIN_PRISM_FISHEYE, RAD_TAN_THIN_PRISM_FISHEYE,
// SIMPLE_FISHEYE and FISHEYE): for r = |q| > ε (DBL_EPSILON, COLMAP's
// branch), θ = atan(r), θ_d = θ·(1 + Σᵢ kᵢ·θ²ⁱ), q_d = s·q with s = θ_d / r; for r ≤ ε, q_d = q.
constexpr double kFisheyeAxisRadius = std::numeric_limits<double>::epsilon();

template <int N, typename T>
Vec2T<T> fisheye_distort(const T& u, const T& v, const T* k) {
  using std::atan;
  using std::sqrt;
  const T r2 = u * u + v * v;
  if (!(r2 > T(kFisheyeAxisRadius * kFisheyeAxisRadius))) return Vec2T<T>(u, v);
  const T r = sqrt(r2);
  const T theta = atan(r);
  const T t2 = theta * theta;
  T polynomial(1.0), t_power = t2;
  for (int i = 0; i < N; ++i, t_power *= t2) polynomial += k[i] * t_power;
  const T theta_d = theta * polynomial;
  return Vec2T<T>(u * theta_d / r, v * theta_d / r);
}

// fisheye_distort, and with `jacobians` its Jacobians (left unset without):
// J_qd_q = s·I₂ + (ds/dr / r)·q·qᵀ with ds/dr = (θ_d′·dθ/dr − s) / r, dθ/dr = 1 / (1 + r²),
// θ_d′ = 1 + Σᵢ (2i + 1)·kᵢ·θ²ⁱ (I₂ on the axis); dq_d/dkᵢ = q·θ²ⁱ⁺¹/r (0 on the axis), stored as
// dqd_dk_per_q[i] = θ²ⁱ⁺¹/r.
template <int N>
struct FisheyeWarp {
  Vec2 q_d;
  Mat2 J_qd_q;
  std::array<double, N> dqd_dk_per_q;
};

template <int N>
FisheyeWarp<N> fisheye_warp(const Vec2& q, const double* k, bool jacobians) {
  FisheyeWarp<N> w;
  const double r2 = q.squaredNorm();
  if (!(r2 > kFisheyeAxisRadius * kFisheyeAxisRadius)) {
    w.q_d = q;
    w.J_qd_q.setIdentity();
    w.dqd_dk_per_q.fill(0.0);
    return w;
  }
  const double r = std::sqrt(r2);
  const double theta = std::atan(r);
  const double t2 = theta * theta;
  double polynomial = 1.0, t_power = t2;  // θ_d / θ
  for (int i = 0; i < N; ++i, t_power *= t2) polynomial += k[i] * t_power;
  const double theta_d = theta * polynomial;
  w.q_d = Vec2(q.x() * theta_d / r, q.y() * theta_d / r);
  if (!jacobians) return w;
  double dpolynomial = 1.0;  // θ_d′
  t_power = t2;
  for (int i = 0; i < N; ++i, t_power *= t2) dpolynomial += (2.0 * i + 3.0) * k[i] * t_power;
  const double s = theta_d / r;
  const double ds_dr_over_r = (dpolynomial / (1.0 + r2) - s) / r2;
  w.J_qd_q = s * Mat2::Identity() + ds_dr_over_r * q * q.transpose();
  double theta_odd = theta * t2 / r;  // θ³ / r
  for (int i = 0; i < N; ++i, theta_odd *= t2) w.dqd_dk_per_q[i] = theta_odd;
  return w;
}

// The focal lengths' indices of a model with NumFocal (1: f, 2: fx, fy) of them first.
template <int NumFocal>
constexpr std::array<int, NumFocal> focal_indices() {
  static_assert(NumFocal == 1 || NumFocal == 2);
  if constexpr (NumFocal == 1) {
    return {0};
  } else {
    return {0, 1};
  }
}

// Writes the focal and principal-point columns of J_uv_params for a model whose params start
// [f, cx, cy] (NumFocal = 1) or [fx, fy, cx, cy] (2): uv = diag(f_x, f_y)·q_d + (cx, cy) gives
// [x_d, 1, 0; y_d, 0, 1] or [x_d, 0, 1, 0; 0, y_d, 0, 1].
template <int NumFocal, class JacobianMap>
void set_focal_principal_point_columns(const Vec2& q_d, JacobianMap* J) {
  static_assert(NumFocal == 1 || NumFocal == 2);
  if constexpr (NumFocal == 1) {
    J->template leftCols<3>() << q_d.x(), 1.0, 0.0,  //
        q_d.y(), 0.0, 1.0;
  } else {
    J->template leftCols<4>() << q_d.x(), 0.0, 1.0, 0.0,  //
        0.0, q_d.y(), 0.0, 1.0;
  }
}

}  // namespace detail

// BAL: params [f, k1, k2];  q = −P/P_z, r = 1 + k1·|q|² + k2·|q|⁴, uv = f·r·q.   [Agarwal10]
// duv/dq = f·(r·I + 2(k1 + 2k2·|q|²)·q·qᵀ);  dq/dP = −(1/P_z)·[I₂ | q];
// duv/d[f, k1, k2] = [r·q, f·|q|²·q, f·|q|⁴·q].
struct BalCameraModel {
  static constexpr CameraModel kModel = CameraModel::kBal;
  static constexpr int kNumParams = 3;
  static constexpr const char* kName = "bal";
  static constexpr int kColmapId = -1;
  static constexpr const char* kColmapName = nullptr;
  static constexpr std::array<const char*, kNumParams> kParamNames = {"f", "k1", "k2"};
  static constexpr std::array<int, 1> kFocal = {0};
  static constexpr std::array<int, 0> kPrincipalPoint = {};
  static constexpr std::array<int, 2> kExtra = {1, 2};

  // bal_project_camera_point, operation for operation.
  template <typename T>
  static bool project(const Vec3T<T>& p_cam, const T* params, Vec2T<T>* uv) {
    if (p_cam.z() == T(0.0)) return false;
    *uv = bal_project_camera_point(p_cam, params);
    return true;
  }

  template <int kStride = kNumParams>
  [[gnu::always_inline]] inline static bool project(const Vec3& p_cam, const double* params,
                                                    Vec2* uv, Mat<2, 3>* J_uv_pcam,
                                                    double* J_uv_params) {
    static_assert(kStride >= kNumParams);
    if (p_cam.z() == 0.0) return false;
    const double inv_z = 1.0 / p_cam.z();
    const Vec2 q(-p_cam.x() * inv_z, -p_cam.y() * inv_z);
    const double s = q.squaredNorm();
    const double r = 1.0 + s * (params[1] + params[2] * s);
    const double fr = params[0] * r;
    *uv = fr * q;
    if (J_uv_pcam != nullptr) {
      const Mat2 J_uv_q = fr * Mat2::Identity() +
                          (2.0 * params[0] * (params[1] + 2.0 * params[2] * s)) * q * q.transpose();
      J_uv_pcam->leftCols<2>() = -inv_z * J_uv_q;
      J_uv_pcam->col(2) = -inv_z * (J_uv_q * q);
    }
    if (J_uv_params != nullptr) {
      detail::CameraJacobianMap<3, kStride> J(J_uv_params);
      J.col(0) = r * q;
      J.col(1) = (params[0] * s) * q;
      J.col(2) = (params[0] * s * s) * q;
    }
    return true;
  }
};

// Pinhole: params [fx, fy, cx, cy];  uv = [fx·X/Z + cx, fy·Y/Z + cy]   [Blanco10, (A.2)]
// (COLMAP PINHOLE); J_uv_pcam [Blanco10, (A.3)];  J_uv_params = [u 0 1 0; 0 v 0 1].
struct PinholeCameraModel {
  static constexpr CameraModel kModel = CameraModel::kPinhole;
  static constexpr int kNumParams = 4;
  static constexpr const char* kName = "pinhole";
  static constexpr int kColmapId = 1;
  static constexpr const char* kColmapName = "PINHOLE";
  static constexpr std::array<const char*, kNumParams> kParamNames = {"fx", "fy", "cx", "cy"};
  static constexpr std::array<int, 2> kFocal = {0, 1};
  static constexpr std::array<int, 2> kPrincipalPoint = {2, 3};
  static constexpr std::array<int, 0> kExtra = {};

  template <typename T>
  static bool project(const Vec3T<T>& p_cam, const T* params, Vec2T<T>* uv) {
    if (p_cam.z() == T(0.0)) return false;
    *uv = Vec2T<T>(params[0] * p_cam.x() / p_cam.z() + params[2],
                   params[1] * p_cam.y() / p_cam.z() + params[3]);
    return true;
  }

  template <int kStride = kNumParams>
  [[gnu::always_inline]] inline static bool project(const Vec3& p_cam, const double* params,
                                                    Vec2* uv, Mat<2, 3>* J_uv_pcam,
                                                    double* J_uv_params) {
    static_assert(kStride >= kNumParams);
    if (p_cam.z() == 0.0) return false;
    *uv = project_pinhole(p_cam, PinholeIntrinsics{params[0], params[1], params[2], params[3]},
                          J_uv_pcam);
    if (J_uv_params != nullptr) {
      const double inv_z = 1.0 / p_cam.z();
      detail::CameraJacobianMap<4, kStride> J(J_uv_params);
      J << p_cam.x() * inv_z, 0.0, 1.0, 0.0,  //
          0.0, p_cam.y() * inv_z, 0.0, 1.0;
    }
    return true;
  }
};

// COLMAP SIMPLE_PINHOLE: params [f, cx, cy];  uv = f·(u, v) + (cx, cy).
// J_uv_q = f·I₂;  J_uv_params = [u 1 0; v 0 1].
struct SimplePinholeCameraModel {
  static constexpr CameraModel kModel = CameraModel::kSimplePinhole;
  static constexpr int kNumParams = 3;
  static constexpr const char* kName = "simple_pinhole";
  static constexpr int kColmapId = 0;
  static constexpr const char* kColmapName = "SIMPLE_PINHOLE";
  static constexpr std::array<const char*, kNumParams> kParamNames = {"f", "cx", "cy"};
  static constexpr std::array<int, 1> kFocal = {0};
  static constexpr std::array<int, 2> kPrincipalPoint = {1, 2};
  static constexpr std::array<int, 0> kExtra = {};

  template <typename T>
  static bool project(const Vec3T<T>& p_cam, const T* params, Vec2T<T>* uv) {
    if (p_cam.z() == T(0.0)) return false;
    const T u = p_cam.x() / p_cam.z();
    const T v = p_cam.y() / p_cam.z();
    *uv = Vec2T<T>(params[0] * u + params[1], params[0] * v + params[2]);
    return true;
  }

  template <int kStride = kNumParams>
  [[gnu::always_inline]] inline static bool project(const Vec3& p_cam, const double* params,
                                                    Vec2* uv, Mat<2, 3>* J_uv_pcam,
                                                    double* J_uv_params) {
    static_assert(kStride >= kNumParams);
    if (p_cam.z() == 0.0) return false;
    const double inv_z = 1.0 / p_cam.z();
    const Vec2 q(p_cam.x() * inv_z, p_cam.y() * inv_z);
    const double f = params[0];
    *uv = Vec2(f * q.x() + params[1], f * q.y() + params[2]);
    if (J_uv_pcam != nullptr) detail::chain_normalized(f * Mat2::Identity(), q, inv_z, J_uv_pcam);
    if (J_uv_params != nullptr) {
      detail::CameraJacobianMap<3, kStride> J(J_uv_params);
      J << q.x(), 1.0, 0.0,  //
          q.y(), 0.0, 1.0;
    }
    return true;
  }
};

// COLMAP SIMPLE_RADIAL: params [f, cx, cy, k];  uv = f·(1 + k·r²)·q + (cx, cy).
// J_uv_q = f·((1 + k·r²)·I₂ + 2k·q·qᵀ);  J_uv_params = [(1 + k·r²)·q, e₁, e₂, f·r²·q].
struct SimpleRadialCameraModel {
  static constexpr CameraModel kModel = CameraModel::kSimpleRadial;
  static constexpr int kNumParams = 4;
  static constexpr const char* kName = "simple_radial";
  static constexpr int kColmapId = 2;
  static constexpr const char* kColmapName = "SIMPLE_RADIAL";
  static constexpr std::array<const char*, kNumParams> kParamNames = {"f", "cx", "cy", "k"};
  static constexpr std::array<int, 1> kFocal = {0};
  static constexpr std::array<int, 2> kPrincipalPoint = {1, 2};
  static constexpr std::array<int, 1> kExtra = {3};

  template <typename T>
  static bool project(const Vec3T<T>& p_cam, const T* params, Vec2T<T>* uv) {
    if (p_cam.z() == T(0.0)) return false;
    const T u = p_cam.x() / p_cam.z();
    const T v = p_cam.y() / p_cam.z();
    const T radial = params[3] * (u * u + v * v);
    *uv = Vec2T<T>(params[0] * (u + u * radial) + params[1],
                   params[0] * (v + v * radial) + params[2]);
    return true;
  }

  template <int kStride = kNumParams>
  [[gnu::always_inline]] inline static bool project(const Vec3& p_cam, const double* params,
                                                    Vec2* uv, Mat<2, 3>* J_uv_pcam,
                                                    double* J_uv_params) {
    static_assert(kStride >= kNumParams);
    if (p_cam.z() == 0.0) return false;
    const double inv_z = 1.0 / p_cam.z();
    const Vec2 q(p_cam.x() * inv_z, p_cam.y() * inv_z);
    const double f = params[0], k = params[3];
    const double r2 = q.squaredNorm();
    const Vec2 q_d = q + (k * r2) * q;  // (u + du, v + dv)
    *uv = Vec2(f * q_d.x() + params[1], f * q_d.y() + params[2]);
    if (J_uv_pcam != nullptr) {
      const Mat2 J_uv_q = f * ((1.0 + k * r2) * Mat2::Identity() + (2.0 * k) * q * q.transpose());
      detail::chain_normalized(J_uv_q, q, inv_z, J_uv_pcam);
    }
    if (J_uv_params != nullptr) {
      detail::CameraJacobianMap<4, kStride> J(J_uv_params);
      J << q_d.x(), 1.0, 0.0, f * r2 * q.x(),  //
          q_d.y(), 0.0, 1.0, f * r2 * q.y();
    }
    return true;
  }
};

// COLMAP RADIAL: params [f, cx, cy, k1, k2];  uv = f·(1 + k1·r² + k2·r⁴)·q + (cx, cy).
// J_uv_q = f·((1 + k1·r² + k2·r⁴)·I₂ + 2(k1 + 2k2·r²)·q·qᵀ);
// J_uv_params = [(1 + k1·r² + k2·r⁴)·q, e₁, e₂, f·r²·q, f·r⁴·q].
struct RadialCameraModel {
  static constexpr CameraModel kModel = CameraModel::kRadial;
  static constexpr int kNumParams = 5;
  static constexpr const char* kName = "radial";
  static constexpr int kColmapId = 3;
  static constexpr const char* kColmapName = "RADIAL";
  static constexpr std::array<const char*, kNumParams> kParamNames = {"f", "cx", "cy", "k1", "k2"};
  static constexpr std::array<int, 1> kFocal = {0};
  static constexpr std::array<int, 2> kPrincipalPoint = {1, 2};
  static constexpr std::array<int, 2> kExtra = {3, 4};

  template <typename T>
  static bool project(const Vec3T<T>& p_cam, const T* params, Vec2T<T>* uv) {
    if (p_cam.z() == T(0.0)) return false;
    const T u = p_cam.x() / p_cam.z();
    const T v = p_cam.y() / p_cam.z();
    const T r2 = u * u + v * v;
    const T radial = params[3] * r2 + params[4] * r2 * r2;
    *uv = Vec2T<T>(params[0] * (u + u * radial) + params[1],
                   params[0] * (v + v * radial) + params[2]);
    return true;
  }

  template <int kStride = kNumParams>
  [[gnu::always_inline]] inline static bool project(const Vec3& p_cam, const double* params,
                                                    Vec2* uv, Mat<2, 3>* J_uv_pcam,
                                                    double* J_uv_params) {
    static_assert(kStride >= kNumParams);
    if (p_cam.z() == 0.0) return false;
    const double inv_z = 1.0 / p_cam.z();
    const Vec2 q(p_cam.x() * inv_z, p_cam.y() * inv_z);
    const double f = params[0], k1 = params[3], k2 = params[4];
    const double r2 = q.squaredNorm();
    const double radial = k1 * r2 + k2 * r2 * r2;
    const Vec2 q_d = q + radial * q;  // (u + du, v + dv)
    *uv = Vec2(f * q_d.x() + params[1], f * q_d.y() + params[2]);
    if (J_uv_pcam != nullptr) {
      const Mat2 J_uv_q = f * ((1.0 + radial) * Mat2::Identity() +
                               (2.0 * (k1 + 2.0 * k2 * r2)) * q * q.transpose());
      detail::chain_normalized(J_uv_q, q, inv_z, J_uv_pcam);
    }
    if (J_uv_params != nullptr) {
      const double fr2 = f * r2;
      detail::CameraJacobianMap<5, kStride> J(J_uv_params);
      J << q_d.x(), 1.0, 0.0, fr2 * q.x(), fr2 * r2 * q.x(),  //
          q_d.y(), 0.0, 1.0, fr2 * q.y(), fr2 * r2 * q.y();
    }
    return true;
  }
};

// COLMAP OPENCV: params [fx, fy, cx, cy, k1, k2, p1, p2];  uv = diag(fx, fy)·(q + d(q)) + (cx, cy),
// d(q) as in the header comment. With ρ = k1·r² + k2·r⁴:
// J_uv_q = diag(fx, fy)·((1 + ρ)·I₂ + 2(k1 + 2k2·r²)·q·qᵀ
//                        + 2·[p1·v + 3p2·u, p1·u + p2·v; p1·u + p2·v, p2·u + 3p1·v]);
// J_uv_params = [u + du, 0, 1, 0, fx·u·r², fx·u·r⁴, fx·2uv, fx·(r² + 2u²);
//                0, v + dv, 0, 1, fy·v·r², fy·v·r⁴, fy·(r² + 2v²), fy·2uv].
struct OpenCVCameraModel {
  static constexpr CameraModel kModel = CameraModel::kOpenCV;
  static constexpr int kNumParams = 8;
  static constexpr const char* kName = "opencv";
  static constexpr int kColmapId = 4;
  static constexpr const char* kColmapName = "OPENCV";
  static constexpr std::array<const char*, kNumParams> kParamNames = {"fx", "fy", "cx", "cy",
                                                                      "k1", "k2", "p1", "p2"};
  static constexpr std::array<int, 2> kFocal = {0, 1};
  static constexpr std::array<int, 2> kPrincipalPoint = {2, 3};
  static constexpr std::array<int, 4> kExtra = {4, 5, 6, 7};

  template <typename T>
  static bool project(const Vec3T<T>& p_cam, const T* params, Vec2T<T>* uv) {
    if (p_cam.z() == T(0.0)) return false;
    const T u = p_cam.x() / p_cam.z();
    const T v = p_cam.y() / p_cam.z();
    const T k1 = params[4], k2 = params[5], p1 = params[6], p2 = params[7];
    const T u2 = u * u, u_v = u * v, v2 = v * v;
    const T r2 = u2 + v2;
    const T radial = k1 * r2 + k2 * r2 * r2;
    const T du = u * radial + T(2.0) * p1 * u_v + p2 * (r2 + T(2.0) * u2);
    const T dv = v * radial + T(2.0) * p2 * u_v + p1 * (r2 + T(2.0) * v2);
    *uv = Vec2T<T>(params[0] * (u + du) + params[2], params[1] * (v + dv) + params[3]);
    return true;
  }

  template <int kStride = kNumParams>
  [[gnu::always_inline]] inline static bool project(const Vec3& p_cam, const double* params,
                                                    Vec2* uv, Mat<2, 3>* J_uv_pcam,
                                                    double* J_uv_params) {
    static_assert(kStride >= kNumParams);
    if (p_cam.z() == 0.0) return false;
    const double inv_z = 1.0 / p_cam.z();
    const double u = p_cam.x() * inv_z, v = p_cam.y() * inv_z;
    const double fx = params[0], fy = params[1];
    const double k1 = params[4], k2 = params[5], p1 = params[6], p2 = params[7];
    const double u2 = u * u, u_v = u * v, v2 = v * v;
    const double r2 = u2 + v2;
    const double radial = k1 * r2 + k2 * r2 * r2;
    const double x_d = u + (u * radial + 2.0 * p1 * u_v + p2 * (r2 + 2.0 * u2));  // u + du
    const double y_d = v + (v * radial + 2.0 * p2 * u_v + p1 * (r2 + 2.0 * v2));  // v + dv
    *uv = Vec2(fx * x_d + params[2], fy * y_d + params[3]);
    if (J_uv_pcam != nullptr) {
      const Vec2 q(u, v);
      // d(q + d(q))/dq, then its rows scaled by fx, fy
      Mat2 J_uv_q =
          (1.0 + radial) * Mat2::Identity() + (2.0 * (k1 + 2.0 * k2 * r2)) * q * q.transpose();
      detail::add_tangential_jacobian(p1, p2, q, &J_uv_q);
      J_uv_q.row(0) *= fx;
      J_uv_q.row(1) *= fy;
      detail::chain_normalized(J_uv_q, q, inv_z, J_uv_pcam);
    }
    if (J_uv_params != nullptr) {
      detail::CameraJacobianMap<8, kStride> J(J_uv_params);
      J << x_d, 0.0, 1.0, 0.0, fx * u * r2, fx * u * r2 * r2, fx * 2.0 * u_v, fx * (r2 + 2.0 * u2),
          0.0, y_d, 0.0, 1.0, fy * v * r2, fy * v * r2 * r2, fy * (r2 + 2.0 * v2), fy * 2.0 * u_v;
    }
    return true;
  }
};

// COLMAP OPENCV_FISHEYE: params [fx, fy, cx, cy, k1, k2, k3, k4];  the equidistant projection
// with a polynomial in θ (Kannala–Brandt, as OpenCV's fisheye module), detail::fisheye_distort
// with N = 4: q_d = s·q, s = θ_d / r; uv = diag(fx, fy)·q_d + (cx, cy).
// J_uv_q = diag(fx, fy)·J_qd_q (detail::fisheye_warp);
// J_uv_params = [x_d, 0, 1, 0, fx·u·θ³/r, fx·u·θ⁵/r, fx·u·θ⁷/r, fx·u·θ⁹/r;
//                0, y_d, 0, 1, fy·v·θ³/r, …] (r ≤ ε: no distortion column).
struct OpenCVFisheyeCameraModel {
  static constexpr CameraModel kModel = CameraModel::kOpenCVFisheye;
  static constexpr int kNumParams = 8;
  static constexpr const char* kName = "opencv_fisheye";
  static constexpr int kColmapId = 5;
  static constexpr const char* kColmapName = "OPENCV_FISHEYE";
  static constexpr std::array<const char*, kNumParams> kParamNames = {"fx", "fy", "cx", "cy",
                                                                      "k1", "k2", "k3", "k4"};
  static constexpr std::array<int, 2> kFocal = {0, 1};
  static constexpr std::array<int, 2> kPrincipalPoint = {2, 3};
  static constexpr std::array<int, 4> kExtra = {4, 5, 6, 7};

  template <typename T>
  static bool project(const Vec3T<T>& p_cam, const T* params, Vec2T<T>* uv) {
    if (p_cam.z() == T(0.0)) return false;
    const Vec2T<T> q_d =
        detail::fisheye_distort<4>(T(p_cam.x() / p_cam.z()), T(p_cam.y() / p_cam.z()), params + 4);
    *uv = Vec2T<T>(params[0] * q_d.x() + params[2], params[1] * q_d.y() + params[3]);
    return true;
  }

  template <int kStride = kNumParams>
  [[gnu::always_inline]] inline static bool project(const Vec3& p_cam, const double* params,
                                                    Vec2* uv, Mat<2, 3>* J_uv_pcam,
                                                    double* J_uv_params) {
    static_assert(kStride >= kNumParams);
    if (p_cam.z() == 0.0) return false;
    const double inv_z = 1.0 / p_cam.z();
    const Vec2 q(p_cam.x() * inv_z, p_cam.y() * inv_z);
    const double fx = params[0], fy = params[1];
    const detail::FisheyeWarp<4> w =
        detail::fisheye_warp<4>(q, params + 4, J_uv_pcam != nullptr || J_uv_params != nullptr);
    *uv = Vec2(fx * w.q_d.x() + params[2], fy * w.q_d.y() + params[3]);
    if (J_uv_pcam != nullptr) {
      Mat2 J_uv_q = w.J_qd_q;
      J_uv_q.row(0) *= fx;
      J_uv_q.row(1) *= fy;
      detail::chain_normalized(J_uv_q, q, inv_z, J_uv_pcam);
    }
    if (J_uv_params != nullptr) {
      detail::CameraJacobianMap<8, kStride> J(J_uv_params);
      detail::set_focal_principal_point_columns<2>(w.q_d, &J);
      for (int i = 0; i < 4; ++i) {
        J(0, 4 + i) = fx * q.x() * w.dqd_dk_per_q[i];
        J(1, 4 + i) = fy * q.y() * w.dqd_dk_per_q[i];
      }
    }
    return true;
  }
};

// COLMAP FULL_OPENCV: params [fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, k5, k6];  OPENCV's
// tangential terms with a rational radial factor ρ = a / b, a = 1 + k1·r² + k2·r⁴ + k3·r⁶,
// b = 1 + k4·r² + k5·r⁴ + k6·r⁶: q_d = ρ·q + t(q), t as OPENCV's, uv = diag(fx, fy)·q_d + (cx, cy).
// J_qd_q = ρ·I₂ + 2·(dρ/dr²)·q·qᵀ + J_t, dρ/dr² = (a′ − ρ·b′) / b, a′ = k1 + 2k2·r² + 3k3·r⁴,
// b′ = k4 + 2k5·r² + 3k6·r⁴, J_t as OPENCV's;
// J_uv_params: fx·u·(r², r⁴, r⁶)/b for k1, k2, k3, −fx·u·ρ·(r², r⁴, r⁶)/b for k4, k5, k6, the
// tangential columns as OPENCV's (row 1 with fy, v).
struct FullOpenCVCameraModel {
  static constexpr CameraModel kModel = CameraModel::kFullOpenCV;
  static constexpr int kNumParams = 12;
  static constexpr const char* kName = "full_opencv";
  static constexpr int kColmapId = 6;
  static constexpr const char* kColmapName = "FULL_OPENCV";
  static constexpr std::array<const char*, kNumParams> kParamNames = {
      "fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6"};
  static constexpr std::array<int, 2> kFocal = {0, 1};
  static constexpr std::array<int, 2> kPrincipalPoint = {2, 3};
  static constexpr std::array<int, 8> kExtra = {4, 5, 6, 7, 8, 9, 10, 11};

  // COLMAP's operations: x_d = u + du with du = u·ρ + t_u − u.
  template <typename T>
  static bool project(const Vec3T<T>& p_cam, const T* params, Vec2T<T>* uv) {
    if (p_cam.z() == T(0.0)) return false;
    const T u = p_cam.x() / p_cam.z();
    const T v = p_cam.y() / p_cam.z();
    const T k1 = params[4], k2 = params[5], p1 = params[6], p2 = params[7];
    const T k3 = params[8], k4 = params[9], k5 = params[10], k6 = params[11];
    const T u2 = u * u, u_v = u * v, v2 = v * v;
    const T r2 = u2 + v2, r4 = r2 * r2, r6 = r4 * r2;
    const T radial =
        (T(1.0) + k1 * r2 + k2 * r4 + k3 * r6) / (T(1.0) + k4 * r2 + k5 * r4 + k6 * r6);
    const T du = u * radial + T(2.0) * p1 * u_v + p2 * (r2 + T(2.0) * u2) - u;
    const T dv = v * radial + T(2.0) * p2 * u_v + p1 * (r2 + T(2.0) * v2) - v;
    *uv = Vec2T<T>(params[0] * (u + du) + params[2], params[1] * (v + dv) + params[3]);
    return true;
  }

  template <int kStride = kNumParams>
  [[gnu::always_inline]] inline static bool project(const Vec3& p_cam, const double* params,
                                                    Vec2* uv, Mat<2, 3>* J_uv_pcam,
                                                    double* J_uv_params) {
    static_assert(kStride >= kNumParams);
    if (p_cam.z() == 0.0) return false;
    const double inv_z = 1.0 / p_cam.z();
    const double u = p_cam.x() * inv_z, v = p_cam.y() * inv_z;
    const double fx = params[0], fy = params[1];
    const double k1 = params[4], k2 = params[5], p1 = params[6], p2 = params[7];
    const double k3 = params[8], k4 = params[9], k5 = params[10], k6 = params[11];
    const double u2 = u * u, u_v = u * v, v2 = v * v;
    const double r2 = u2 + v2, r4 = r2 * r2, r6 = r4 * r2;
    const double inv_b = 1.0 / (1.0 + k4 * r2 + k5 * r4 + k6 * r6);
    const double radial = (1.0 + k1 * r2 + k2 * r4 + k3 * r6) * inv_b;
    const double x_d = u + (u * radial + 2.0 * p1 * u_v + p2 * (r2 + 2.0 * u2) - u);
    const double y_d = v + (v * radial + 2.0 * p2 * u_v + p1 * (r2 + 2.0 * v2) - v);
    *uv = Vec2(fx * x_d + params[2], fy * y_d + params[3]);
    if (J_uv_pcam != nullptr) {
      const Vec2 q(u, v);
      const double da = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2);
      const double db = k4 + r2 * (2.0 * k5 + 3.0 * k6 * r2);
      const double dradial_dr2 = (da - radial * db) * inv_b;
      Mat2 J_uv_q = radial * Mat2::Identity() + (2.0 * dradial_dr2) * q * q.transpose();
      detail::add_tangential_jacobian(p1, p2, q, &J_uv_q);
      J_uv_q.row(0) *= fx;
      J_uv_q.row(1) *= fy;
      detail::chain_normalized(J_uv_q, q, inv_z, J_uv_pcam);
    }
    if (J_uv_params != nullptr) {
      detail::CameraJacobianMap<12, kStride> J(J_uv_params);
      const double a_x = fx * u * inv_b, a_y = fy * v * inv_b;  // d(uv)/d(a), per unit of r^2i
      const double b_x = -a_x * radial, b_y = -a_y * radial;    // d(uv)/d(b), likewise
      J << x_d, 0.0, 1.0, 0.0, a_x * r2, a_x * r4, fx * 2.0 * u_v, fx * (r2 + 2.0 * u2), a_x * r6,
          b_x * r2, b_x * r4, b_x * r6,  //
          0.0, y_d, 0.0, 1.0, a_y * r2, a_y * r4, fy * (r2 + 2.0 * v2), fy * 2.0 * u_v, a_y * r6,
          b_y * r2, b_y * r4, b_y * r6;
    }
    return true;
  }
};

// COLMAP FOV: params [fx, fy, cx, cy, omega];  the field-of-view model (Devernay and Faugeras,
// 2001; Google Tango's): q_d = F·q, F = atan(2r·tan(ω/2)) / (r·ω), uv = diag(fx, fy)·q_d + (cx,
// cy). Where F is 0/0, COLMAP's two series (ε = 1e-4, COLMAP's choice), first match wins:
//   ω² < ε:  F = 1 − ω²/12 + ω²·r²/3. COLMAP 3.8 uses this series of its undistortion here; the
//            series of F itself is 1 + ω²/12 − ω²·r²/3. se3ba keeps COLMAP's, so that its cost is
//            COLMAP's.
//   r² < ε:  F = 2t·(3 − 4r²·t²) / (3ω), t = tan(ω/2)
// J_uv_q = diag(fx, fy)·(F·I₂ + 2·F_r²·q·qᵀ);  J_uv_params = [x_d, 0, 1, 0, fx·u·F_ω;
// 0, y_d, 0, 1, fy·v·F_ω], with the derivatives (F_r², F_ω) = (∂F/∂r², ∂F/∂ω) of each branch:
//   ω² < ε:  (ω²/3, 2ω·r²/3 − ω/6)
//   r² < ε:  (−8t³/(3ω), ((1 − 4r²·t²)·(1 + t²) − F) / ω)
//   else:    ((2t/((1 + a²)·ω) − F) / (2r²), ((1 + t²)/(1 + a²) − F) / ω), a = 2r·t
struct FovCameraModel {
  static constexpr CameraModel kModel = CameraModel::kFov;
  static constexpr int kNumParams = 5;
  static constexpr const char* kName = "fov";
  static constexpr int kColmapId = 7;
  static constexpr const char* kColmapName = "FOV";
  static constexpr std::array<const char*, kNumParams> kParamNames = {"fx", "fy", "cx", "cy",
                                                                      "omega"};
  static constexpr std::array<int, 2> kFocal = {0, 1};
  static constexpr std::array<int, 2> kPrincipalPoint = {2, 3};
  static constexpr std::array<int, 1> kExtra = {4};
  static constexpr double kSeriesEpsilon = 1e-4;  // COLMAP's ε, on ω² and on r²

  template <typename T>
  static bool project(const Vec3T<T>& p_cam, const T* params, Vec2T<T>* uv) {
    if (p_cam.z() == T(0.0)) return false;
    using std::atan;
    using std::sqrt;
    using std::tan;
    const T u = p_cam.x() / p_cam.z();
    const T v = p_cam.y() / p_cam.z();
    const T omega = params[4];
    const T r2 = u * u + v * v;
    const T omega2 = omega * omega;
    T factor;
    if (omega2 < T(kSeriesEpsilon)) {
      factor = T(1.0) - omega2 / T(12.0) + omega2 * r2 / T(3.0);
    } else if (r2 < T(kSeriesEpsilon)) {
      const T t = tan(omega / T(2.0));
      factor = T(2.0) * t * (T(3.0) - T(4.0) * r2 * t * t) / (T(3.0) * omega);
    } else {
      const T r = sqrt(r2);
      factor = atan(T(2.0) * r * tan(omega / T(2.0))) / (r * omega);
    }
    *uv = Vec2T<T>(params[0] * (u * factor) + params[2], params[1] * (v * factor) + params[3]);
    return true;
  }

  template <int kStride = kNumParams>
  [[gnu::always_inline]] inline static bool project(const Vec3& p_cam, const double* params,
                                                    Vec2* uv, Mat<2, 3>* J_uv_pcam,
                                                    double* J_uv_params) {
    static_assert(kStride >= kNumParams);
    if (p_cam.z() == 0.0) return false;
    const double inv_z = 1.0 / p_cam.z();
    const Vec2 q(p_cam.x() * inv_z, p_cam.y() * inv_z);
    const double fx = params[0], fy = params[1], omega = params[4];
    const double r2 = q.squaredNorm();
    const double omega2 = omega * omega;
    double factor, dfactor_dr2, dfactor_domega;
    if (omega2 < kSeriesEpsilon) {
      factor = 1.0 - omega2 / 12.0 + omega2 * r2 / 3.0;
      dfactor_dr2 = omega2 / 3.0;
      dfactor_domega = omega * (2.0 * r2 / 3.0 - 1.0 / 6.0);
    } else if (r2 < kSeriesEpsilon) {
      const double t = std::tan(0.5 * omega), t2 = t * t;
      factor = 2.0 * t * (3.0 - 4.0 * r2 * t2) / (3.0 * omega);
      dfactor_dr2 = -8.0 * t2 * t / (3.0 * omega);
      dfactor_domega = ((1.0 - 4.0 * r2 * t2) * (1.0 + t2) - factor) / omega;
    } else {
      const double r = std::sqrt(r2);
      const double t = std::tan(0.5 * omega);
      const double a = 2.0 * r * t;
      factor = std::atan(a) / (r * omega);
      const double inv_1_a2 = 1.0 / (1.0 + a * a);
      dfactor_dr2 = (2.0 * t * inv_1_a2 / omega - factor) / (2.0 * r2);
      dfactor_domega = ((1.0 + t * t) * inv_1_a2 - factor) / omega;
    }
    const Vec2 q_d = factor * q;
    *uv = Vec2(fx * q_d.x() + params[2], fy * q_d.y() + params[3]);
    if (J_uv_pcam != nullptr) {
      Mat2 J_uv_q = factor * Mat2::Identity() + (2.0 * dfactor_dr2) * q * q.transpose();
      J_uv_q.row(0) *= fx;
      J_uv_q.row(1) *= fy;
      detail::chain_normalized(J_uv_q, q, inv_z, J_uv_pcam);
    }
    if (J_uv_params != nullptr) {
      detail::CameraJacobianMap<5, kStride> J(J_uv_params);
      J << q_d.x(), 0.0, 1.0, 0.0, fx * q.x() * dfactor_domega,  //
          0.0, q_d.y(), 0.0, 1.0, fy * q.y() * dfactor_domega;
    }
    return true;
  }
};

// COLMAP SIMPLE_RADIAL_FISHEYE (params [f, cx, cy, k]) and RADIAL_FISHEYE ([f, cx, cy, k1, k2]):
// OPENCV_FISHEYE's projection with one focal length and the first N of its k:
// uv = f·q_d + (cx, cy), q_d = detail::fisheye_distort<N>;  J_uv_q = f·J_qd_q;
// J_uv_params = [x_d, 1, 0, f·u·θ³/r, (f·u·θ⁵/r); y_d, 0, 1, f·v·θ³/r, (f·v·θ⁵/r)].
template <int N>
struct RadialFisheyeCameraModelN {
  static_assert(N == 1 || N == 2);
  static constexpr CameraModel kModel =
      N == 1 ? CameraModel::kSimpleRadialFisheye : CameraModel::kRadialFisheye;
  static constexpr int kNumParams = 3 + N;
  static constexpr const char* kName = N == 1 ? "simple_radial_fisheye" : "radial_fisheye";
  static constexpr int kColmapId = N == 1 ? 8 : 9;
  static constexpr const char* kColmapName = N == 1 ? "SIMPLE_RADIAL_FISHEYE" : "RADIAL_FISHEYE";
  static constexpr std::array<const char*, kNumParams> param_names() {
    if constexpr (N == 1) {
      return {"f", "cx", "cy", "k"};
    } else {
      return {"f", "cx", "cy", "k1", "k2"};
    }
  }
  static constexpr std::array<const char*, kNumParams> kParamNames = param_names();
  static constexpr std::array<int, 1> kFocal = {0};
  static constexpr std::array<int, 2> kPrincipalPoint = {1, 2};
  static constexpr std::array<int, N> extra_indices() {
    if constexpr (N == 1) {
      return {3};
    } else {
      return {3, 4};
    }
  }
  static constexpr std::array<int, N> kExtra = extra_indices();

  template <typename T>
  static bool project(const Vec3T<T>& p_cam, const T* params, Vec2T<T>* uv) {
    if (p_cam.z() == T(0.0)) return false;
    const Vec2T<T> q_d =
        detail::fisheye_distort<N>(T(p_cam.x() / p_cam.z()), T(p_cam.y() / p_cam.z()), params + 3);
    *uv = Vec2T<T>(params[0] * q_d.x() + params[1], params[0] * q_d.y() + params[2]);
    return true;
  }

  template <int kStride = kNumParams>
  [[gnu::always_inline]] inline static bool project(const Vec3& p_cam, const double* params,
                                                    Vec2* uv, Mat<2, 3>* J_uv_pcam,
                                                    double* J_uv_params) {
    static_assert(kStride >= kNumParams);
    if (p_cam.z() == 0.0) return false;
    const double inv_z = 1.0 / p_cam.z();
    const Vec2 q(p_cam.x() * inv_z, p_cam.y() * inv_z);
    const double f = params[0];
    const detail::FisheyeWarp<N> w =
        detail::fisheye_warp<N>(q, params + 3, J_uv_pcam != nullptr || J_uv_params != nullptr);
    *uv = Vec2(f * w.q_d.x() + params[1], f * w.q_d.y() + params[2]);
    if (J_uv_pcam != nullptr) {
      detail::chain_normalized(Mat2(f * w.J_qd_q), q, inv_z, J_uv_pcam);
    }
    if (J_uv_params != nullptr) {
      detail::CameraJacobianMap<kNumParams, kStride> J(J_uv_params);
      detail::set_focal_principal_point_columns<1>(w.q_d, &J);
      for (int i = 0; i < N; ++i) {
        J(0, 3 + i) = f * q.x() * w.dqd_dk_per_q[i];
        J(1, 3 + i) = f * q.y() * w.dqd_dk_per_q[i];
      }
    }
    return true;
  }
};
using SimpleRadialFisheyeCameraModel = RadialFisheyeCameraModelN<1>;
using RadialFisheyeCameraModel = RadialFisheyeCameraModelN<2>;

// COLMAP THIN_PRISM_FISHEYE: params [fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, sx1, sy1];  OPENCV's
// distortion with four radial terms and a thin prism, applied to the equidistant warp
// w = detail::fisheye_distort<0>(q) = (θ/r)·q of q:
// q_d = (1 + κ)·w + t(w) + (sx1, sy1)·ρ², ρ² = |w|², κ = k1·ρ² + k2·ρ⁴ + k3·ρ⁶ + k4·ρ⁸, t as
// OPENCV's; uv = diag(fx, fy)·q_d + (cx, cy).
// J_qd_q = ((1 + κ)·I₂ + 2κ′·w·wᵀ + J_t(w) + 2·(sx1, sy1)ᵀ·wᵀ)·J_w_q, κ′ = dκ/dρ²;
// J_uv_params: fx·w_u·(ρ², ρ⁴, ρ⁶, ρ⁸) for k1, k2, k3, k4, OPENCV's tangential columns at w, and
// (fx·ρ², 0), (0, fy·ρ²) for sx1, sy1 (row 1 with fy, w_v).
struct ThinPrismFisheyeCameraModel {
  static constexpr CameraModel kModel = CameraModel::kThinPrismFisheye;
  static constexpr int kNumParams = 12;
  static constexpr const char* kName = "thin_prism_fisheye";
  static constexpr int kColmapId = 10;
  static constexpr const char* kColmapName = "THIN_PRISM_FISHEYE";
  static constexpr std::array<const char*, kNumParams> kParamNames = {
      "fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3", "k4", "sx1", "sy1"};
  static constexpr std::array<int, 2> kFocal = {0, 1};
  static constexpr std::array<int, 2> kPrincipalPoint = {2, 3};
  static constexpr std::array<int, 8> kExtra = {4, 5, 6, 7, 8, 9, 10, 11};

  template <typename T>
  static bool project(const Vec3T<T>& p_cam, const T* params, Vec2T<T>* uv) {
    if (p_cam.z() == T(0.0)) return false;
    const Vec2T<T> w =
        detail::fisheye_distort<0>(T(p_cam.x() / p_cam.z()), T(p_cam.y() / p_cam.z()), params);
    const T k1 = params[4], k2 = params[5], p1 = params[6], p2 = params[7];
    const T k3 = params[8], k4 = params[9], sx1 = params[10], sy1 = params[11];
    const T u = w.x(), v = w.y();
    const T u2 = u * u, u_v = u * v, v2 = v * v;
    const T r2 = u2 + v2, r4 = r2 * r2, r6 = r4 * r2, r8 = r6 * r2;
    const T radial = k1 * r2 + k2 * r4 + k3 * r6 + k4 * r8;
    const T du = u * radial + T(2.0) * p1 * u_v + p2 * (r2 + T(2.0) * u2) + sx1 * r2;
    const T dv = v * radial + T(2.0) * p2 * u_v + p1 * (r2 + T(2.0) * v2) + sy1 * r2;
    *uv = Vec2T<T>(params[0] * (u + du) + params[2], params[1] * (v + dv) + params[3]);
    return true;
  }

  template <int kStride = kNumParams>
  [[gnu::always_inline]] inline static bool project(const Vec3& p_cam, const double* params,
                                                    Vec2* uv, Mat<2, 3>* J_uv_pcam,
                                                    double* J_uv_params) {
    static_assert(kStride >= kNumParams);
    if (p_cam.z() == 0.0) return false;
    const double inv_z = 1.0 / p_cam.z();
    const Vec2 q(p_cam.x() * inv_z, p_cam.y() * inv_z);
    const double fx = params[0], fy = params[1];
    const double k1 = params[4], k2 = params[5], p1 = params[6], p2 = params[7];
    const double k3 = params[8], k4 = params[9], sx1 = params[10], sy1 = params[11];
    const detail::FisheyeWarp<0> warp = detail::fisheye_warp<0>(q, nullptr, J_uv_pcam != nullptr);
    const Vec2& w = warp.q_d;
    const double u = w.x(), v = w.y();
    const double u2 = u * u, u_v = u * v, v2 = v * v;
    const double r2 = u2 + v2, r4 = r2 * r2, r6 = r4 * r2, r8 = r6 * r2;
    const double radial = k1 * r2 + k2 * r4 + k3 * r6 + k4 * r8;
    const double x_d = u + (u * radial + 2.0 * p1 * u_v + p2 * (r2 + 2.0 * u2) + sx1 * r2);
    const double y_d = v + (v * radial + 2.0 * p2 * u_v + p1 * (r2 + 2.0 * v2) + sy1 * r2);
    *uv = Vec2(fx * x_d + params[2], fy * y_d + params[3]);
    if (J_uv_pcam != nullptr) {
      const double dradial = k1 + r2 * (2.0 * k2 + r2 * (3.0 * k3 + r2 * 4.0 * k4));
      Mat2 J_qd_w = (1.0 + radial) * Mat2::Identity() + (2.0 * dradial) * w * w.transpose() +
                    2.0 * Vec2(sx1, sy1) * w.transpose();
      detail::add_tangential_jacobian(p1, p2, w, &J_qd_w);
      Mat2 J_uv_q = J_qd_w * warp.J_qd_q;
      J_uv_q.row(0) *= fx;
      J_uv_q.row(1) *= fy;
      detail::chain_normalized(J_uv_q, q, inv_z, J_uv_pcam);
    }
    if (J_uv_params != nullptr) {
      detail::CameraJacobianMap<12, kStride> J(J_uv_params);
      J << x_d, 0.0, 1.0, 0.0, fx * u * r2, fx * u * r4, fx * 2.0 * u_v, fx * (r2 + 2.0 * u2),
          fx * u * r6, fx * u * r8, fx * r2, 0.0,  //
          0.0, y_d, 0.0, 1.0, fy * v * r2, fy * v * r4, fy * (r2 + 2.0 * v2), fy * 2.0 * u_v,
          fy * v * r6, fy * v * r8, 0.0, fy * r2;
    }
    return true;
  }
};

// COLMAP RAD_TAN_THIN_PRISM_FISHEYE: params [fx, fy, cx, cy, k0, k1, k2, k3, k4, k5, p0, p1, s0,
// s1, s2, s3] (Project Aria's Fisheye624);  on the equidistant warp w = (θ/r)·q
// (detail::fisheye_distort<0>), θ² = |w|²: a radial factor g = 1 + Σᵢ kᵢ·θ²⁽ⁱ⁺¹⁾, x = g·w, then
// OPENCV's tangential terms with (p1, p2) = (p1, p0) and a thin prism (s0·ρ² + s1·ρ⁴, s2·ρ² +
// s3·ρ⁴), ρ² = |x|²: q_d = x + t(x) + s(x), uv = diag(fx, fy)·q_d + (cx, cy).
// J_qd_q = J_qd_x·(g·I₂ + 2g′·w·wᵀ)·J_w_q, g′ = dg/dθ², J_qd_x = I₂ + J_t(x) + J_s(x),
// J_s = 2·[(s0 + 2s1·ρ²)·xᵀ; (s2 + 2s3·ρ²)·xᵀ];
// J_uv_params: diag(fx, fy)·J_qd_x·w·θ²⁽ⁱ⁺¹⁾ for kᵢ, (ρ² + 2x², 2xy) for p0, (2xy, ρ² + 2y²) for
// p1, (ρ², 0), (ρ⁴, 0), (0, ρ²), (0, ρ⁴) for s0..s3 (rows times fx, fy).
struct RadTanThinPrismFisheyeCameraModel {
  static constexpr CameraModel kModel = CameraModel::kRadTanThinPrismFisheye;
  static constexpr int kNumParams = 16;
  static constexpr const char* kName = "rad_tan_thin_prism_fisheye";
  static constexpr int kColmapId = 11;
  static constexpr const char* kColmapName = "RAD_TAN_THIN_PRISM_FISHEYE";
  static constexpr std::array<const char*, kNumParams> kParamNames = {
      "fx", "fy", "cx", "cy", "k0", "k1", "k2", "k3",
      "k4", "k5", "p0", "p1", "s0", "s1", "s2", "s3"};
  static constexpr std::array<int, 2> kFocal = {0, 1};
  static constexpr std::array<int, 2> kPrincipalPoint = {2, 3};
  static constexpr std::array<int, 12> kExtra = {4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15};

  template <typename T>
  static bool project(const Vec3T<T>& p_cam, const T* params, Vec2T<T>* uv) {
    if (p_cam.z() == T(0.0)) return false;
    const Vec2T<T> w =
        detail::fisheye_distort<0>(T(p_cam.x() / p_cam.z()), T(p_cam.y() / p_cam.z()), params);
    const T theta2 = w.x() * w.x() + w.y() * w.y();
    T g(1.0), theta_power(1.0);
    for (int i = 0; i < 6; ++i) {
      theta_power *= theta2;
      g += params[4 + i] * theta_power;
    }
    const T x = g * w.x(), y = g * w.y();
    const T p0 = params[10], p1 = params[11];
    const T rho2 = x * x + y * y, rho4 = rho2 * rho2;
    const T x_d = x + T(2.0) * p1 * x * y + p0 * (rho2 + T(2.0) * x * x) + params[12] * rho2 +
                  params[13] * rho4;
    const T y_d = y + T(2.0) * p0 * x * y + p1 * (rho2 + T(2.0) * y * y) + params[14] * rho2 +
                  params[15] * rho4;
    *uv = Vec2T<T>(params[0] * x_d + params[2], params[1] * y_d + params[3]);
    return true;
  }

  template <int kStride = kNumParams>
  [[gnu::always_inline]] inline static bool project(const Vec3& p_cam, const double* params,
                                                    Vec2* uv, Mat<2, 3>* J_uv_pcam,
                                                    double* J_uv_params) {
    static_assert(kStride >= kNumParams);
    if (p_cam.z() == 0.0) return false;
    const double inv_z = 1.0 / p_cam.z();
    const Vec2 q(p_cam.x() * inv_z, p_cam.y() * inv_z);
    const double fx = params[0], fy = params[1];
    const double p0 = params[10], p1 = params[11];
    const double s0 = params[12], s1 = params[13], s2 = params[14], s3 = params[15];
    const detail::FisheyeWarp<0> warp = detail::fisheye_warp<0>(q, nullptr, J_uv_pcam != nullptr);
    const Vec2& w = warp.q_d;
    const double theta2 = w.squaredNorm();
    std::array<double, 6> theta_powers;  // θ², θ⁴, …, θ¹²
    double g = 1.0, dg = 0.0, theta_power = 1.0;
    for (int i = 0; i < 6; ++i) {
      dg += (i + 1) * params[4 + i] * theta_power;
      theta_power *= theta2;
      theta_powers[i] = theta_power;
      g += params[4 + i] * theta_power;
    }
    const Vec2 x = g * w;
    const double xx = x.x() * x.x(), xy = x.x() * x.y(), yy = x.y() * x.y();
    const double rho2 = xx + yy, rho4 = rho2 * rho2;
    const double x_d = x.x() + 2.0 * p1 * xy + p0 * (rho2 + 2.0 * xx) + s0 * rho2 + s1 * rho4;
    const double y_d = x.y() + 2.0 * p0 * xy + p1 * (rho2 + 2.0 * yy) + s2 * rho2 + s3 * rho4;
    *uv = Vec2(fx * x_d + params[2], fy * y_d + params[3]);
    if (J_uv_pcam == nullptr && J_uv_params == nullptr) return true;
    Mat2 J_qd_x = Mat2::Identity();
    detail::add_tangential_jacobian(p1, p0, x, &J_qd_x);
    J_qd_x.row(0) += (2.0 * (s0 + 2.0 * s1 * rho2)) * x.transpose();
    J_qd_x.row(1) += (2.0 * (s2 + 2.0 * s3 * rho2)) * x.transpose();
    if (J_uv_pcam != nullptr) {
      const Mat2 J_x_w = g * Mat2::Identity() + (2.0 * dg) * w * w.transpose();
      Mat2 J_uv_q = J_qd_x * J_x_w * warp.J_qd_q;
      J_uv_q.row(0) *= fx;
      J_uv_q.row(1) *= fy;
      detail::chain_normalized(J_uv_q, q, inv_z, J_uv_pcam);
    }
    if (J_uv_params != nullptr) {
      detail::CameraJacobianMap<16, kStride> J(J_uv_params);
      const Vec2 J_qd_w = J_qd_x * w;
      detail::set_focal_principal_point_columns<2>(Vec2(x_d, y_d), &J);
      for (int i = 0; i < 6; ++i) {
        J(0, 4 + i) = fx * J_qd_w.x() * theta_powers[i];
        J(1, 4 + i) = fy * J_qd_w.y() * theta_powers[i];
      }
      J.template rightCols<6>() << fx * (rho2 + 2.0 * xx), fx * 2.0 * xy, fx * rho2, fx * rho4, 0.0,
          0.0,  //
          fy * 2.0 * xy, fy * (rho2 + 2.0 * yy), 0.0, 0.0, fy * rho2, fy * rho4;
    }
    return true;
  }
};

// COLMAP SIMPLE_DIVISION (params [f, cx, cy, k]) and DIVISION ([fx, fy, cx, cy, k]): Fitzgibbon's
// one-parameter division model (2001), q = x_d / (1 + k·|x_d|²) solved for x_d: with r² = |q|²,
// D = 1 − 4k·r² > 0, s = 2 / (1 + √D): q_d = s·q, uv = diag(f_x, f_y)·q_d + (cx, cy). Later
// COLMAP writes it on (X, Y, Z) as r = 2 / (Z + √(Z² − 4k·(X² + Y²))), which is s / Z
// for Z > 0; se3ba divides by Z as for every model. D ≤ 0 (k > 0 far off the axis) does not
// project: false, as P_z == 0 (COLMAP projects D = 0 and refuses D < 0).
// ds/dr² = k·s² / √D, ds/dk = r²·s² / √D;  J_qd_q = s·I₂ + 2·(ds/dr²)·q·qᵀ;
// J_uv_params = [x_d, (0,) 1, 0, f_x·u·ds/dk; (0,) y_d, 0, 1, f_y·v·ds/dk].
template <int NumFocal>
struct DivisionCameraModelN {
  static_assert(NumFocal == 1 || NumFocal == 2);
  static constexpr CameraModel kModel =
      NumFocal == 1 ? CameraModel::kSimpleDivision : CameraModel::kDivision;
  static constexpr int kNumParams = NumFocal + 3;
  static constexpr const char* kName = NumFocal == 1 ? "simple_division" : "division";
  static constexpr int kColmapId = NumFocal == 1 ? 12 : 13;
  static constexpr const char* kColmapName = NumFocal == 1 ? "SIMPLE_DIVISION" : "DIVISION";
  static constexpr std::array<const char*, kNumParams> param_names() {
    if constexpr (NumFocal == 1) {
      return {"f", "cx", "cy", "k"};
    } else {
      return {"fx", "fy", "cx", "cy", "k"};
    }
  }
  static constexpr std::array<const char*, kNumParams> kParamNames = param_names();
  static constexpr std::array<int, NumFocal> kFocal = detail::focal_indices<NumFocal>();
  static constexpr std::array<int, 2> kPrincipalPoint = {NumFocal, NumFocal + 1};
  static constexpr std::array<int, 1> kExtra = {NumFocal + 2};

  template <typename T>
  static bool project(const Vec3T<T>& p_cam, const T* params, Vec2T<T>* uv) {
    using std::sqrt;
    if (p_cam.z() == T(0.0)) return false;
    const T u = p_cam.x() / p_cam.z(), v = p_cam.y() / p_cam.z();
    const T discriminant = T(1.0) - T(4.0) * params[NumFocal + 2] * (u * u + v * v);
    if (!(discriminant > T(0.0))) return false;
    const T s = T(2.0) / (T(1.0) + sqrt(discriminant));
    *uv = Vec2T<T>(params[0] * (s * u) + params[NumFocal],
                   params[NumFocal - 1] * (s * v) + params[NumFocal + 1]);
    return true;
  }

  template <int kStride = kNumParams>
  [[gnu::always_inline]] inline static bool project(const Vec3& p_cam, const double* params,
                                                    Vec2* uv, Mat<2, 3>* J_uv_pcam,
                                                    double* J_uv_params) {
    static_assert(kStride >= kNumParams);
    if (p_cam.z() == 0.0) return false;
    const double inv_z = 1.0 / p_cam.z();
    const Vec2 q(p_cam.x() * inv_z, p_cam.y() * inv_z);
    const double fx = params[0], fy = params[NumFocal - 1], k = params[NumFocal + 2];
    const double r2 = q.squaredNorm();
    const double discriminant = 1.0 - 4.0 * k * r2;
    if (!(discriminant > 0.0)) return false;
    const double root = std::sqrt(discriminant);
    const double s = 2.0 / (1.0 + root);
    const Vec2 q_d = s * q;
    *uv = Vec2(fx * q_d.x() + params[NumFocal], fy * q_d.y() + params[NumFocal + 1]);
    const double s2_over_root = s * s / root;
    if (J_uv_pcam != nullptr) {
      Mat2 J_uv_q = s * Mat2::Identity() + (2.0 * k * s2_over_root) * q * q.transpose();
      J_uv_q.row(0) *= fx;
      J_uv_q.row(1) *= fy;
      detail::chain_normalized(J_uv_q, q, inv_z, J_uv_pcam);
    }
    if (J_uv_params != nullptr) {
      detail::CameraJacobianMap<kNumParams, kStride> J(J_uv_params);
      const double ds_dk = r2 * s2_over_root;
      detail::set_focal_principal_point_columns<NumFocal>(q_d, &J);
      J(0, NumFocal + 2) = fx * q.x() * ds_dk;
      J(1, NumFocal + 2) = fy * q.y() * ds_dk;
    }
    return true;
  }
};
using SimpleDivisionCameraModel = DivisionCameraModelN<1>;
using DivisionCameraModel = DivisionCameraModelN<2>;

// COLMAP SIMPLE_FISHEYE (params [f, cx, cy]) and FISHEYE ([fx, fy, cx, cy]): the equidistant
// projection without distortion, q_d = (θ/r)·q = detail::fisheye_distort<0>,
// uv = diag(f_x, f_y)·q_d + (cx, cy);  J_uv_q = diag(f_x, f_y)·J_qd_q (detail::fisheye_warp);
// J_uv_params = [x_d, (0,) 1, 0; (0,) y_d, 0, 1].
template <int NumFocal>
struct EquidistantCameraModelN {
  static_assert(NumFocal == 1 || NumFocal == 2);
  static constexpr CameraModel kModel =
      NumFocal == 1 ? CameraModel::kSimpleFisheye : CameraModel::kFisheye;
  static constexpr int kNumParams = NumFocal + 2;
  static constexpr const char* kName = NumFocal == 1 ? "simple_fisheye" : "fisheye";
  static constexpr int kColmapId = NumFocal == 1 ? 14 : 15;
  static constexpr const char* kColmapName = NumFocal == 1 ? "SIMPLE_FISHEYE" : "FISHEYE";
  static constexpr std::array<const char*, kNumParams> param_names() {
    if constexpr (NumFocal == 1) {
      return {"f", "cx", "cy"};
    } else {
      return {"fx", "fy", "cx", "cy"};
    }
  }
  static constexpr std::array<const char*, kNumParams> kParamNames = param_names();
  static constexpr std::array<int, NumFocal> kFocal = detail::focal_indices<NumFocal>();
  static constexpr std::array<int, 2> kPrincipalPoint = {NumFocal, NumFocal + 1};
  static constexpr std::array<int, 0> kExtra = {};

  template <typename T>
  static bool project(const Vec3T<T>& p_cam, const T* params, Vec2T<T>* uv) {
    if (p_cam.z() == T(0.0)) return false;
    const Vec2T<T> q_d =
        detail::fisheye_distort<0>(T(p_cam.x() / p_cam.z()), T(p_cam.y() / p_cam.z()), params);
    *uv = Vec2T<T>(params[0] * q_d.x() + params[NumFocal],
                   params[NumFocal - 1] * q_d.y() + params[NumFocal + 1]);
    return true;
  }

  template <int kStride = kNumParams>
  [[gnu::always_inline]] inline static bool project(const Vec3& p_cam, const double* params,
                                                    Vec2* uv, Mat<2, 3>* J_uv_pcam,
                                                    double* J_uv_params) {
    static_assert(kStride >= kNumParams);
    if (p_cam.z() == 0.0) return false;
    const double inv_z = 1.0 / p_cam.z();
    const Vec2 q(p_cam.x() * inv_z, p_cam.y() * inv_z);
    const double fx = params[0], fy = params[NumFocal - 1];
    const detail::FisheyeWarp<0> w = detail::fisheye_warp<0>(q, nullptr, J_uv_pcam != nullptr);
    *uv = Vec2(fx * w.q_d.x() + params[NumFocal], fy * w.q_d.y() + params[NumFocal + 1]);
    if (J_uv_pcam != nullptr) {
      Mat2 J_uv_q = w.J_qd_q;
      J_uv_q.row(0) *= fx;
      J_uv_q.row(1) *= fy;
      detail::chain_normalized(J_uv_q, q, inv_z, J_uv_pcam);
    }
    if (J_uv_params != nullptr) {
      detail::CameraJacobianMap<kNumParams, kStride> J(J_uv_params);
      detail::set_focal_principal_point_columns<NumFocal>(w.q_d, &J);
    }
    return true;
  }
};
using SimpleFisheyeCameraModel = EquidistantCameraModelN<1>;
using FisheyeCameraModel = EquidistantCameraModelN<2>;

// COLMAP EUCM: params [fx, fy, cx, cy, alpha, beta];  the enhanced unified camera model
// (Khomutenko, Garcia and Martinet, 2016): with r² = |q|², ρ = √(β·r² + 1) and
// d = α·ρ + 1 − α > 0, q_d = q / d, uv = diag(fx, fy)·q_d + (cx, cy). COLMAP writes it on
// (X, Y, Z) as (X, Y) / (α·√(β·(X² + Y²) + Z²) + (1 − α)·Z), the same for Z > 0; β·r² + 1 ≤ 0
// or d ≤ 0 does not project (false). COLMAP keeps α in [0, 1] and β > 0 when it estimates them;
// the projection needs neither.
// J_qd_q = (1/d)·(I₂ − (α·β / (ρ·d))·q·qᵀ);  dq_d/dα = −q·(ρ − 1) / d², dq_d/dβ = −q·α·r² /
// (2ρ·d²); J_uv_params = [x_d, 0, 1, 0, fx·u·(·), fx·u·(·); 0, y_d, 0, 1, fy·v·(·), fy·v·(·)].
struct EucmCameraModel {
  static constexpr CameraModel kModel = CameraModel::kEucm;
  static constexpr int kNumParams = 6;
  static constexpr const char* kName = "eucm";
  static constexpr int kColmapId = 16;
  static constexpr const char* kColmapName = "EUCM";
  static constexpr std::array<const char*, kNumParams> kParamNames = {"fx", "fy",    "cx",
                                                                      "cy", "alpha", "beta"};
  static constexpr std::array<int, 2> kFocal = {0, 1};
  static constexpr std::array<int, 2> kPrincipalPoint = {2, 3};
  static constexpr std::array<int, 2> kExtra = {4, 5};

  template <typename T>
  static bool project(const Vec3T<T>& p_cam, const T* params, Vec2T<T>* uv) {
    using std::sqrt;
    if (p_cam.z() == T(0.0)) return false;
    const T u = p_cam.x() / p_cam.z(), v = p_cam.y() / p_cam.z();
    const T alpha = params[4], beta = params[5];
    const T rho2 = beta * (u * u + v * v) + T(1.0);
    if (!(rho2 > T(0.0))) return false;
    const T d = alpha * sqrt(rho2) + (T(1.0) - alpha);
    if (!(d > T(0.0))) return false;
    *uv = Vec2T<T>(params[0] * (u / d) + params[2], params[1] * (v / d) + params[3]);
    return true;
  }

  template <int kStride = kNumParams>
  [[gnu::always_inline]] inline static bool project(const Vec3& p_cam, const double* params,
                                                    Vec2* uv, Mat<2, 3>* J_uv_pcam,
                                                    double* J_uv_params) {
    static_assert(kStride >= kNumParams);
    if (p_cam.z() == 0.0) return false;
    const double inv_z = 1.0 / p_cam.z();
    const Vec2 q(p_cam.x() * inv_z, p_cam.y() * inv_z);
    const double fx = params[0], fy = params[1], alpha = params[4], beta = params[5];
    const double r2 = q.squaredNorm();
    const double rho2 = beta * r2 + 1.0;
    if (!(rho2 > 0.0)) return false;
    const double rho = std::sqrt(rho2);
    const double d = alpha * rho + (1.0 - alpha);
    if (!(d > 0.0)) return false;
    const double inv_d = 1.0 / d;
    const Vec2 q_d = inv_d * q;
    *uv = Vec2(fx * q_d.x() + params[2], fy * q_d.y() + params[3]);
    if (J_uv_pcam != nullptr) {
      Mat2 J_uv_q = inv_d * (Mat2::Identity() - (alpha * beta * inv_d / rho) * q * q.transpose());
      J_uv_q.row(0) *= fx;
      J_uv_q.row(1) *= fy;
      detail::chain_normalized(J_uv_q, q, inv_z, J_uv_pcam);
    }
    if (J_uv_params != nullptr) {
      detail::CameraJacobianMap<6, kStride> J(J_uv_params);
      const double inv_d2 = inv_d * inv_d;
      const double dqd_dalpha_per_q = -(rho - 1.0) * inv_d2;
      const double dqd_dbeta_per_q = -alpha * r2 * inv_d2 / (2.0 * rho);
      J << q_d.x(), 0.0, 1.0, 0.0, fx * q.x() * dqd_dalpha_per_q, fx * q.x() * dqd_dbeta_per_q,  //
          0.0, q_d.y(), 0.0, 1.0, fy * q.y() * dqd_dalpha_per_q, fy * q.y() * dqd_dbeta_per_q;
    }
    return true;
  }
};

// Every model's struct, in CameraModel order.
using CameraModelTypes = std::tuple<
    BalCameraModel, PinholeCameraModel, SimplePinholeCameraModel, SimpleRadialCameraModel,
    RadialCameraModel, OpenCVCameraModel, OpenCVFisheyeCameraModel, FullOpenCVCameraModel,
    FovCameraModel, SimpleRadialFisheyeCameraModel, RadialFisheyeCameraModel,
    ThinPrismFisheyeCameraModel, RadTanThinPrismFisheyeCameraModel, SimpleDivisionCameraModel,
    DivisionCameraModel, SimpleFisheyeCameraModel, FisheyeCameraModel, EucmCameraModel>;
constexpr int kNumCameraModels = std::tuple_size_v<CameraModelTypes>;

namespace detail {
template <std::size_t... I>
constexpr bool in_enum_order(std::index_sequence<I...>) {
  return ((std::tuple_element_t<I, CameraModelTypes>::kModel == static_cast<CameraModel>(I)) &&
          ...);
}
}  // namespace detail
static_assert(detail::in_enum_order(std::make_index_sequence<kNumCameraModels>{}),
              "CameraModelTypes must list the models in CameraModel order");

// Calls f(XCameraModel{}) for the model: the one runtime → compile-time dispatch (f must return
// the same type for every model). Throws std::invalid_argument for a value outside the enum.
template <class F>
decltype(auto) visit_camera_model(CameraModel model, F&& f) {
  switch (model) {
    case CameraModel::kBal:
      return f(BalCameraModel{});
    case CameraModel::kPinhole:
      return f(PinholeCameraModel{});
    case CameraModel::kSimplePinhole:
      return f(SimplePinholeCameraModel{});
    case CameraModel::kSimpleRadial:
      return f(SimpleRadialCameraModel{});
    case CameraModel::kRadial:
      return f(RadialCameraModel{});
    case CameraModel::kOpenCV:
      return f(OpenCVCameraModel{});
    case CameraModel::kOpenCVFisheye:
      return f(OpenCVFisheyeCameraModel{});
    case CameraModel::kFullOpenCV:
      return f(FullOpenCVCameraModel{});
    case CameraModel::kFov:
      return f(FovCameraModel{});
    case CameraModel::kSimpleRadialFisheye:
      return f(SimpleRadialFisheyeCameraModel{});
    case CameraModel::kRadialFisheye:
      return f(RadialFisheyeCameraModel{});
    case CameraModel::kThinPrismFisheye:
      return f(ThinPrismFisheyeCameraModel{});
    case CameraModel::kRadTanThinPrismFisheye:
      return f(RadTanThinPrismFisheyeCameraModel{});
    case CameraModel::kSimpleDivision:
      return f(SimpleDivisionCameraModel{});
    case CameraModel::kDivision:
      return f(DivisionCameraModel{});
    case CameraModel::kSimpleFisheye:
      return f(SimpleFisheyeCameraModel{});
    case CameraModel::kFisheye:
      return f(FisheyeCameraModel{});
    case CameraModel::kEucm:
      return f(EucmCameraModel{});
  }
  throw std::invalid_argument("visit_camera_model: not a CameraModel value " +
                              std::to_string(static_cast<int>(model)));
}

// The facts of one model at run time, copied from its struct.
struct CameraModelInfo {
  CameraModel model;
  const char* name;         // kName
  int colmap_id;            // kColmapId, −1 when COLMAP has no such model
  const char* colmap_name;  // kColmapName, nullptr when COLMAP has no such model
  int num_params;
  std::vector<std::string> param_names;
  std::vector<int> focal, principal_point, extra;
};

// The info of `model` (throws std::invalid_argument outside the enum).
const CameraModelInfo& camera_model_info(CameraModel model);
// Every model, in enum order.
const std::vector<CameraModelInfo>& camera_model_infos();
// The model with COLMAP's id / name (COLMAP's cameras.txt, cameras.bin); nullopt for models
// se3ba does not support.
std::optional<CameraModel> camera_model_from_colmap_id(int id);
std::optional<CameraModel> camera_model_from_colmap_name(const std::string& name);
// The COLMAP models se3ba supports, by COLMAP id, for error messages:
// "SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, ..., FISHEYE, EUCM".
std::string supported_colmap_camera_models();
// The same models by se3ba's names (flags, files), for help texts and messages:
// "simple_pinhole, pinhole, ..., eucm".
std::string supported_colmap_camera_model_names();
// Throws InvalidValueError("<what>: ...") unless params holds the model's num_params finite
// values and every focal length is > 0.
void check_camera_params(CameraModel model, const double* params, int num_params,
                         const std::string& what);

}  // namespace se3ba
