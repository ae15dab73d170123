// What the camera-pose block of a bundle-adjustment problem stores and how it is updated:
// the Parameterization and Convention enums of DESIGN.md, their names (for flags and reports),
// and their block sizes.
//
// clang-format off
//   name                 ambient  tangent  storage                    update
//   ypr                  6        6        [x y z yaw pitch roll]     x + δ
//   quat                 7        7        [x y z qr qx qy qz]        x + δ (normalized in the cost)
//   quat_manifold        7        6        [x y z qr qx qy qz]        Euclidean(3) × QuaternionManifold
//   se3                  12       6        vec([R|t]) column-major    e^ε·x (or x·e^ε)
//   se3_quat             7        6        [x y z qr qx qy qz]        e^ε·x (or x·e^ε)
//   se3_decoupled        12       6        vec([R|t]) column-major    R ← Exp(ω)·R, t ← t + δt
//   se3_chart            6        6        ξ = [ρ; ω] around an anchor ξ + δ (chart.h: the left update
//                                          pose D(ξ) = [Exp(ω)R_a | Exp(ω)t_a + ρ]  to first order)
//   angle_axis_autodiff  6        6        [angle-axis(3), t(3)]      x + δ (Ceres bundle_adjuster)
// clang-format on
//
// Convention: world-to-camera (block stores D, p_cam = D ⊕ p, (10.17)) or camera-pose (block
// stores the camera pose D, p_cam = p ⊖ D, (10.20)).   [Blanco10]
#pragma once

#include <string>

#include "se3ba/problems/camera_models.h"

namespace se3ba {

enum class Parameterization {
  kSE3,
  kSE3Quat,
  kSE3Decoupled,
  kSE3Chart,
  kQuat,
  kQuatManifold,
  kYPR,
  kAngleAxisAutodiff
};
enum class Convention { kWorldToCamera, kCameraPose };

// How a camera enters the ceres::Problem. kJoint: one parameter block [pose | intrinsics] per
// camera, the layout of Ceres' bundle_adjuster; with a 6-dof pose and BAL intrinsics its tangent
// is 9, a size Ceres' Schur eliminator has a fixed-size specialization for (<2, 3, 9>).
// kSplit: two blocks, pose and intrinsics (tangent 6 and 3: the dynamic-size eliminator).
enum class CameraBlock { kJoint, kSplit };

// Every parameterization, in the order of the enum (for loops in apps and tests).
inline constexpr Parameterization kAllParameterizations[] = {
    Parameterization::kSE3,          Parameterization::kSE3Quat,
    Parameterization::kSE3Decoupled, Parameterization::kSE3Chart,
    Parameterization::kQuat,         Parameterization::kQuatManifold,
    Parameterization::kYPR,          Parameterization::kAngleAxisAutodiff};
inline constexpr Convention kAllConventions[] = {Convention::kWorldToCamera,
                                                 Convention::kCameraPose};

// Names: se3 se3_quat se3_decoupled se3_chart quat quat_manifold ypr angle_axis_autodiff.
// parse_* throw InvalidValueError listing the valid names.
Parameterization parse_parameterization(const std::string& s);
std::string to_string(Parameterization p);

// Names: world-to-camera, camera-pose.
Convention parse_convention(const std::string& s);
std::string to_string(Convention c);

// Names: joint, split.
CameraBlock parse_camera_block(const std::string& s);
std::string to_string(CameraBlock b);

// Names: bal, pinhole.
CameraModel parse_camera_model(const std::string& s);
std::string to_string(CameraModel m);

// Size of the stored pose block (ambient) and of its update (tangent), table above.
int pose_ambient_size(Parameterization p);
int pose_tangent_size(Parameterization p);

// Number of intrinsic parameters: BAL [f, k1, k2] = 3, pinhole [fx, fy, cx, cy] = 4.
int intrinsics_size(CameraModel m);

// True for the parameterizations whose pose block gets a ceres::Manifold.
bool has_manifold(Parameterization p);

// True where the UpdateSide option matters (se3, se3_quat, se3_decoupled).
bool has_update_side(Parameterization p);

}  // namespace se3ba
