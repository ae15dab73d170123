// Pinhole projection and its manifold Jacobians, Appendix A [Blanco10].
//
// Camera looks down +z (Fig. A.1, docs/design.md); intrinsics fx, fy, cx, cy, no distortion.
// ε = [t; ω] (9.18), left update e^ε·A (10.6), Jacobians at ε = 0. A is a 3×4 [R_A | t_A].
//   project_exp_A_p:       uv = h(e^ε ⊕ A ⊕ p)     (A is world-to-camera, p_cam = A ⊕ p)
//   project_p_minus_exp_A: uv = h(p ⊖ (e^ε ⊕ A))   (A is the camera pose,  p_cam = p ⊖ A)
// Jacobians are compact chain-rule products of small blocks. Double versions with Jacobians;
// scalar-templated forward versions (no Jacobians) for Ceres Jets.
#pragma once

#include <cassert>

#include "se3ba/core/lie.h"
#include "se3ba/core/matrix_ops.h"
#include "se3ba/core/types.h"

namespace se3ba {

// Intrinsic parameters of an ideal pinhole camera, matrix M of (A.1).
struct PinholeIntrinsics {
  double fx, fy, cx, cy;
};

// h(p) = [cx + fx·px/pz, cy + fy·py/pz]   [Blanco10, (A.2)]; pz != 0 (asserted).
// J_uv_p = [fx/pz 0 −fx·px/pz²; 0 fy/pz −fy·py/pz²]   [Blanco10, (A.3)]
inline Vec2 project_pinhole(const Vec3& p_cam, const PinholeIntrinsics& k,
                            Mat<2, 3>* J_uv_p = nullptr) {
  assert(p_cam.z() != 0.0);
  const double inv_z = 1.0 / p_cam.z();
  const double x = p_cam.x() * inv_z;
  const double y = p_cam.y() * inv_z;
  if (J_uv_p != nullptr) {
    *J_uv_p << k.fx * inv_z, 0.0, -k.fx * x * inv_z,  //
        0.0, k.fy * inv_z, -k.fy * y * inv_z;
  }
  return Vec2(k.cx + k.fx * x, k.cy + k.fy * y);
}

// Scalar-templated (A.2), forward only (T = double or ceres::Jet).
template <typename T>
inline VecT<T, 2> project_pinhole(const Vec3T<T>& p_cam, const PinholeIntrinsics& k) {
  return VecT<T, 2>(T(k.cx) + T(k.fx) * p_cam.x() / p_cam.z(),
                    T(k.cy) + T(k.fy) * p_cam.y() / p_cam.z());
}

// uv = h(e^ε ⊕ A ⊕ p) at ε=0, g = A ⊕ p   [Blanco10, §A.2]
// J_uv_p   = ∂h/∂g(g)·R_A                 (A.6)
// J_uv_eps = ∂h/∂g(g)·[I₃ | −[g]×]        (A.8), with (10.18)
inline Vec2 project_exp_A_p(const PoseMat& A, const Vec3& p, const PinholeIntrinsics& k,
                            Mat<2, 3>* J_uv_p = nullptr, Mat<2, 6>* J_uv_eps = nullptr) {
  const Vec3 g = compose_point(A, p);
  Mat<2, 3> J_uv_g;
  const Vec2 uv = project_pinhole(g, k, &J_uv_g);
  if (J_uv_p != nullptr) *J_uv_p = J_uv_g * A.leftCols<3>();
  if (J_uv_eps != nullptr) {
    J_uv_eps->leftCols<3>() = J_uv_g;
    J_uv_eps->rightCols<3>() = -J_uv_g * hat(g);
  }
  return uv;
}

// Scalar-templated h(A ⊕ p), forward only.
template <typename T>
inline VecT<T, 2> project_exp_A_p(const PoseMatT<T>& A, const Vec3T<T>& p,
                                  const PinholeIntrinsics& k) {
  return project_pinhole(Vec3T<T>(compose_point(A, p)), k);
}

// uv = h(p ⊖ (e^ε ⊕ A)) at ε=0, l = p ⊖ A = R_Aᵀ·(p − t_A)   [Blanco10, §A.3]
// J_uv_p   = ∂h/∂l(l)·R_Aᵀ                          (A.11)
// J_uv_eps = ∂h/∂l(l)·[−R_Aᵀ | R_Aᵀ·[p]×]           (A.13) with the compact (10.20)
//          = [−J_uv_p | J_uv_p·[p]×]
inline Vec2 project_p_minus_exp_A(const Vec3& p, const PoseMat& A, const PinholeIntrinsics& k,
                                  Mat<2, 3>* J_uv_p = nullptr, Mat<2, 6>* J_uv_eps = nullptr) {
  const Vec3 l = inverse_compose_point(p, A);
  Mat<2, 3> J_uv_l;
  const Vec2 uv = project_pinhole(l, k, &J_uv_l);
  if (J_uv_p != nullptr || J_uv_eps != nullptr) {
    const Mat<2, 3> J_uv_pw = J_uv_l * A.leftCols<3>().transpose();
    if (J_uv_p != nullptr) *J_uv_p = J_uv_pw;
    if (J_uv_eps != nullptr) {
      J_uv_eps->leftCols<3>() = -J_uv_pw;
      J_uv_eps->rightCols<3>() = J_uv_pw * hat(p);
    }
  }
  return uv;
}

// Scalar-templated h(p ⊖ A), forward only.
template <typename T>
inline VecT<T, 2> project_p_minus_exp_A(const Vec3T<T>& p, const PoseMatT<T>& A,
                                        const PinholeIntrinsics& k) {
  return project_pinhole(Vec3T<T>(inverse_compose_point(p, A)), k);
}

}  // namespace se3ba
