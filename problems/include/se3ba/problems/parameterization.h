// What the camera-pose block of a bundle-adjustment problem stores and how it is updated: one
// descriptor per parameterization (kParameterizations below, the one place its rules live), the
// Convention and CameraBlock enums, and their names (for flags and reports).
//
// clang-format off
//   name                 ambient  tangent  storage                    update
//   se3                  12       6        vec([R|t]) column-major    e^ε·x (or x·e^ε)
//   se3_quat             7        6        [x y z qr qx qy qz]        e^ε·x (or x·e^ε)
//   se3_decoupled        12       6        vec([R|t]) column-major    R ← Exp(ω)·R, t ← t + δt
//   se3_chart            6        6        ξ = [ρ; ω] around an anchor ξ + δ (chart.h: the left update
//                                          pose and pivot c,          to first order)
//                                          D(ξ) = [Exp(ω)R_a | Exp(ω)(t_a − c) + c + ρ]
//   quat                 7        7        [x y z qr qx qy qz]        x + δ (normalized in the cost)
//   quat_manifold        7        6        [x y z qr qx qy qz]        Euclidean(3) × QuaternionManifold
//   ypr                  6        6        [x y z yaw pitch roll]     x + δ
//   angle_axis_autodiff  6        6        [angle-axis(3), t(3)]      x + δ (Ceres bundle_adjuster)
// clang-format on
//
// Convention: world-to-camera (block stores D, p_cam = D ⊕ p, (10.17)) or camera-pose (block
// stores the camera pose D, p_cam = p ⊖ D, (10.20)).   [Blanco10]
//
// Adding a parameterization: a Parameterization value, its row in kParameterizations, its pose
// model in problems/src/reprojection.h (or an autodiff functor) and its store/load.
#pragma once

#include <memory>
#include <string>

#include "se3ba/ceres/manifolds.h"
#include "se3ba/core/types.h"
#include "se3ba/problems/camera_models.h"
#include "se3ba/problems/chart.h"

namespace ceres {
class CostFunction;
class Manifold;
}  // namespace ceres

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
// is 9, a size Ceres' Schur eliminator has a fixed-size specialization for (<2, 3, 9>). Needs one
// intrinsics block per image. kSplit: two blocks, pose and intrinsics (intrinsics may be shared
// by many images, as COLMAP's cameras are).
enum class CameraBlock { kJoint, kSplit };

struct CostArgs;

// One parameterization: its facts and its behaviour. Block contents are in the convention's pose
// D (world-to-camera D = T_cam_world, camera-pose D = T_world_cam); `anchor` is the chart's
// anchor for se3_chart and ignored by the others.
struct ParameterizationInfo {
  Parameterization id;
  const char* name;
  int ambient_size;         // doubles stored in the pose block
  int tangent_size;         // dimension of the update
  bool has_update_side;     // the UpdateSide option matters (left e^ε·x or right x·e^ε)
  bool has_manifold;        // the pose block gets a ceres::Manifold
  bool chart;               // stored as chart coordinates around a per-camera anchor
  int translation_x_index;  // the tangent coordinate that moves the translation's x (a gauge)
  // What the tangent coordinates are, for reports: with the left update (or the only one) and
  // with the right update (nullptr: no update side); %P stands for the stored pose's name.
  const char* tangent_left;
  const char* tangent_right;
  // The pose block's manifold (nullptr: Euclidean).
  std::unique_ptr<ceres::Manifold> (*make_manifold)(UpdateSide update);
  // The reprojection cost of one observation (costs.h).
  std::unique_ptr<ceres::CostFunction> (*make_cost)(const CostArgs& args);
  // Writes D into the block (quaternions come out unit with qr ≥ 0), and reads it back.
  void (*store)(const PoseMat& D, const ChartAnchor& anchor, double* block);
  PoseMat (*load)(const double* block, const ChartAnchor& anchor);
};

// The descriptor functions, one instantiation per parameterization (parameterization.cc,
// costs_*.cc).
template <Parameterization P>
std::unique_ptr<ceres::Manifold> make_manifold_for(UpdateSide update);
template <Parameterization P>
std::unique_ptr<ceres::CostFunction> make_cost_for(const CostArgs& args);
template <Parameterization P>
void store_pose_for(const PoseMat& D, const ChartAnchor& anchor, double* block);
template <Parameterization P>
PoseMat load_pose_for(const double* block, const ChartAnchor& anchor);

#define SE3BA_PARAMETERIZATION_BEHAVIOUR(P)                                     \
  &make_manifold_for<Parameterization::P>, &make_cost_for<Parameterization::P>, \
      &store_pose_for<Parameterization::P>, &load_pose_for<Parameterization::P>

// Every parameterization, in the order of the enum.
// clang-format off
inline constexpr ParameterizationInfo kParameterizations[] = {
    {Parameterization::kSE3, "se3", 12, 6, true, true, false, 0,
     "se(3) tangent eps = [t; w] of %P, left update (e^eps * D)",
     "se(3) tangent eps = [t; w] of %P, right update (D * e^eps)",
     SE3BA_PARAMETERIZATION_BEHAVIOUR(kSE3)},
    {Parameterization::kSE3Quat, "se3_quat", 7, 6, true, true, false, 0,
     "se(3) tangent eps = [t; w] of %P, left update (e^eps * D)",
     "se(3) tangent eps = [t; w] of %P, right update (D * e^eps)",
     SE3BA_PARAMETERIZATION_BEHAVIOUR(kSE3Quat)},
    {Parameterization::kSE3Decoupled, "se3_decoupled", 12, 6, true, true, false, 0,
     "[dt; w] of %P: t <- t + dt, R <- Exp(w) * R",
     "[dt; w] of %P: t <- t + dt, R <- R * Exp(w)",
     SE3BA_PARAMETERIZATION_BEHAVIOUR(kSE3Decoupled)},
    {Parameterization::kSE3Chart, "se3_chart", 6, 6, false, false, true, 0,
     "chart coordinates xi = [t; w] of %P anchored at the solution (xi = 0), where they are the "
     "se(3) tangent of the left update e^eps * D", nullptr,
     SE3BA_PARAMETERIZATION_BEHAVIOUR(kSE3Chart)},
    {Parameterization::kQuat, "quat", 7, 7, false, false, false, 0,
     "[dx dy dz; dq(3)] of %P: R^3 x Ceres QuaternionManifold set on the 7 additive parameters "
     "for the estimate (the quaternion's norm is unobservable); dq is half the rotation vector, "
     "left-multiplied", nullptr,
     SE3BA_PARAMETERIZATION_BEHAVIOUR(kQuat)},
    {Parameterization::kQuatManifold, "quat_manifold", 7, 6, false, true, false, 0,
     "tangent of R^3 x Ceres QuaternionManifold of %P in the block's storage order; the "
     "quaternion part is half the rotation vector, left-multiplied", nullptr,
     SE3BA_PARAMETERIZATION_BEHAVIOUR(kQuatManifold)},
    {Parameterization::kYPR, "ypr", 6, 6, false, false, false, 0,
     "[dx dy dz dyaw dpitch droll] of %P (additive YPR storage)", nullptr,
     SE3BA_PARAMETERIZATION_BEHAVIOUR(kYPR)},
    {Parameterization::kAngleAxisAutodiff, "angle_axis_autodiff", 6, 6, false, false, false, 3,
     "[d angle_axis(3), dt(3)] of %P (additive BAL storage)", nullptr,
     SE3BA_PARAMETERIZATION_BEHAVIOUR(kAngleAxisAutodiff)},
};
// clang-format on
#undef SE3BA_PARAMETERIZATION_BEHAVIOUR

constexpr const ParameterizationInfo& parameterization_info(Parameterization p) {
  return kParameterizations[static_cast<int>(p)];
}

// Compile-time facts of a parameterization, from its descriptor.
template <Parameterization P>
struct ParameterizationTraits {
  static constexpr int kAmbientSize = parameterization_info(P).ambient_size;
  static constexpr int kTangentSize = parameterization_info(P).tangent_size;
};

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
// Every parameterization's name, comma-separated (usage texts).
std::string parameterization_names();

// Names: world-to-camera, camera-pose.
Convention parse_convention(const std::string& s);
std::string to_string(Convention c);

// Names: joint, split.
CameraBlock parse_camera_block(const std::string& s);
std::string to_string(CameraBlock b);

// Names: camera_model_info(m).name (bal, pinhole, simple_pinhole, simple_radial, radial, opencv).
CameraModel parse_camera_model(const std::string& s);
std::string to_string(CameraModel m);

// Size of the stored pose block (ambient) and of its update (tangent), table above.
int pose_ambient_size(Parameterization p);
int pose_tangent_size(Parameterization p);

// The descriptor's tangent text with the stored pose named for the convention ("T_cam_world
// (world-to-camera, as stored)" or "T_world_cam (the camera pose, as stored)").
std::string describe_tangent(Parameterization p, Convention c, UpdateSide update);

// Number of intrinsic parameters of a camera model (camera_models.h).
int intrinsics_size(CameraModel m);

// True for the parameterizations whose pose block gets a ceres::Manifold.
bool has_manifold(Parameterization p);

// True where the UpdateSide option matters (se3, se3_quat, se3_decoupled).
bool has_update_side(Parameterization p);

}  // namespace se3ba
