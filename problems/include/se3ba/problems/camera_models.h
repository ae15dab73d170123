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
// Both project()s return false, writing nothing, when P_z == 0.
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
  kFullOpenCV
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
// with a polynomial in θ (Kannala–Brandt, as OpenCV's fisheye module): for r = |q| > ε,
// θ = atan(r), θ_d = θ·(1 + k1·θ² + k2·θ⁴ + k3·θ⁶ + k4·θ⁸), q_d = s·q with s = θ_d / r; for
// r ≤ ε (COLMAP's branch), q_d = q. uv = diag(fx, fy)·q_d + (cx, cy).
// J_qd_q = s·I₂ + (ds/dr / r)·q·qᵀ, ds/dr = (θ_d′(θ)·dθ/dr − s) / r, dθ/dr = 1 / (1 + r²),
// θ_d′ = 1 + 3k1·θ² + 5k2·θ⁴ + 7k3·θ⁶ + 9k4·θ⁸ (r ≤ ε: I₂);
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
  static constexpr double kAxisRadius = std::numeric_limits<double>::epsilon();  // COLMAP's ε

  template <typename T>
  static bool project(const Vec3T<T>& p_cam, const T* params, Vec2T<T>* uv) {
    if (p_cam.z() == T(0.0)) return false;
    using std::atan;
    using std::sqrt;
    const T u = p_cam.x() / p_cam.z();
    const T v = p_cam.y() / p_cam.z();
    T x_d = u, y_d = v;
    const T r2 = u * u + v * v;
    if (r2 > T(kAxisRadius * kAxisRadius)) {
      const T r = sqrt(r2);
      const T theta = atan(r);
      const T t2 = theta * theta, t4 = t2 * t2, t6 = t4 * t2, t8 = t4 * t4;
      const T theta_d =
          theta * (T(1.0) + params[4] * t2 + params[5] * t4 + params[6] * t6 + params[7] * t8);
      x_d = u * theta_d / r;
      y_d = v * theta_d / r;
    }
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
    const double k1 = params[4], k2 = params[5], k3 = params[6], k4 = params[7];
    const double r2 = q.squaredNorm();
    const bool off_axis = r2 > kAxisRadius * kAxisRadius;
    double r = 1.0, theta = 0.0, t2 = 0.0, s = 1.0;
    Vec2 q_d = q;
    if (off_axis) {  // the templated project's operations
      r = std::sqrt(r2);
      theta = std::atan(r);
      t2 = theta * theta;
      const double t4 = t2 * t2, t6 = t4 * t2, t8 = t4 * t4;
      const double theta_d = theta * (1.0 + k1 * t2 + k2 * t4 + k3 * t6 + k4 * t8);
      q_d = Vec2(q.x() * theta_d / r, q.y() * theta_d / r);
      s = theta_d / r;
    }
    *uv = Vec2(fx * q_d.x() + params[2], fy * q_d.y() + params[3]);
    if (J_uv_pcam != nullptr) {
      Mat2 J_uv_q = s * Mat2::Identity();
      if (off_axis) {
        const double dtheta_d =
            1.0 + t2 * (3.0 * k1 + t2 * (5.0 * k2 + t2 * (7.0 * k3 + t2 * 9.0 * k4)));
        const double ds_dr_over_r = (dtheta_d / (1.0 + r2) - s) / r2;
        J_uv_q += ds_dr_over_r * q * q.transpose();
      }
      J_uv_q.row(0) *= fx;
      J_uv_q.row(1) *= fy;
      detail::chain_normalized(J_uv_q, q, inv_z, J_uv_pcam);
    }
    if (J_uv_params != nullptr) {
      detail::CameraJacobianMap<8, kStride> J(J_uv_params);
      J(0, 0) = q_d.x();
      J(0, 1) = 0.0;
      J(0, 2) = 1.0;
      J(0, 3) = 0.0;
      J(1, 0) = 0.0;
      J(1, 1) = q_d.y();
      J(1, 2) = 0.0;
      J(1, 3) = 1.0;
      double theta_power = off_axis ? theta * t2 / r : 0.0;  // θ^(2i+1) / r
      for (int i = 0; i < 4; ++i, theta_power *= t2) {
        J(0, 4 + i) = fx * q.x() * theta_power;
        J(1, 4 + i) = fy * q.y() * theta_power;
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

// Every model's struct, in CameraModel order.
using CameraModelTypes = std::tuple<BalCameraModel, PinholeCameraModel, SimplePinholeCameraModel,
                                    SimpleRadialCameraModel, RadialCameraModel, OpenCVCameraModel,
                                    OpenCVFisheyeCameraModel, FullOpenCVCameraModel>;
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
// "SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV, OPENCV_FISHEYE, FULL_OPENCV".
std::string supported_colmap_camera_models();
// Throws InvalidValueError("<what>: ...") unless params holds the model's num_params finite
// values and every focal length is > 0.
void check_camera_params(CameraModel model, const double* params, int num_params,
                         const std::string& what);

}  // namespace se3ba
