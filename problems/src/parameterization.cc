#include "se3ba/problems/parameterization.h"

#include <ceres/manifold.h>
#include <ceres/product_manifold.h>
#include <ceres/rotation.h>

#include <array>
#include <utility>

#include "se3ba/core/conversions.h"
#include "se3ba/core/errors.h"
#include "se3ba/core/matrix_ops.h"
#include "se3ba/problems/chart.h"

namespace se3ba {
namespace {

constexpr std::array<std::pair<Convention, const char*>, 2> kConventionNames = {{
    {Convention::kWorldToCamera, "world-to-camera"},
    {Convention::kCameraPose, "camera-pose"},
}};

constexpr std::array<std::pair<CameraBlock, const char*>, 2> kCameraBlockNames = {{
    {CameraBlock::kJoint, "joint"},
    {CameraBlock::kSplit, "split"},
}};

[[noreturn]] void unknown_name(const std::string& s, const char* what, const std::string& valid) {
  throw InvalidValueError("unknown " + std::string(what) + " '" + s +
                          "'; expected one of: " + valid);
}

template <typename E, size_t N>
E parse_name(const std::array<std::pair<E, const char*>, N>& names, const std::string& s,
             const char* what) {
  std::string valid;
  for (const auto& [value, name] : names) {
    if (s == name) return value;
    valid += valid.empty() ? "" : ", ";
    valid += name;
  }
  unknown_name(s, what, valid);
}

template <typename E, size_t N>
std::string name_of(const std::array<std::pair<E, const char*>, N>& names, E value) {
  for (const auto& [v, name] : names) {
    if (v == value) return name;
  }
  return "unknown";
}

}  // namespace

// ---- the descriptors' manifolds, store and load ------------------------------------------

template <Parameterization P>
std::unique_ptr<ceres::Manifold> make_manifold_for(UpdateSide update) {
  if constexpr (P == Parameterization::kSE3) {
    return make_se3_manifold("matrix", update);
  } else if constexpr (P == Parameterization::kSE3Quat) {
    return make_se3_manifold("quat", update);
  } else if constexpr (P == Parameterization::kSE3Decoupled) {
    return make_se3_manifold("decoupled", update);
  } else if constexpr (P == Parameterization::kQuatManifold) {
    // [x y z | qr qx qy qz]: Ceres' quaternion order is [w x y z], the same as ours.
    return std::make_unique<
        ceres::ProductManifold<ceres::EuclideanManifold<3>, ceres::QuaternionManifold>>();
  } else {
    return nullptr;  // Euclidean: se3_chart (in ξ, chart.h), quat, ypr, angle_axis_autodiff
  }
}

template <Parameterization P>
void store_pose_for(const PoseMat& D, const ChartAnchor& anchor, double* block) {
  if constexpr (P == Parameterization::kSE3 || P == Parameterization::kSE3Decoupled) {
    Eigen::Map<Vec12>{block} = vec(D);
  } else if constexpr (P == Parameterization::kSE3Quat || P == Parameterization::kQuat ||
                       P == Parameterization::kQuatManifold) {
    Eigen::Map<PoseQuat>{block} = to_quat(D);
  } else if constexpr (P == Parameterization::kYPR) {
    Eigen::Map<PoseYPR>{block} = to_ypr(D);
  } else if constexpr (P == Parameterization::kSE3Chart) {
    Eigen::Map<Vec6>{block} = pose_to_chart(anchor, D);
  } else {
    static_assert(P == Parameterization::kAngleAxisAutodiff);
    const Mat3 R = D.leftCols<3>();
    ceres::RotationMatrixToAngleAxis(R.data(), block);
    Eigen::Map<Vec3>{block + 3} = D.col(3);
  }
}

template <Parameterization P>
PoseMat load_pose_for(const double* block, const ChartAnchor& anchor) {
  if constexpr (P == Parameterization::kSE3 || P == Parameterization::kSE3Decoupled) {
    return unvec(Vec12(Eigen::Map<const Vec12>(block)));
  } else if constexpr (P == Parameterization::kSE3Quat || P == Parameterization::kQuat ||
                       P == Parameterization::kQuatManifold) {
    return to_matrix(PoseQuat(Eigen::Map<const PoseQuat>(block)));
  } else if constexpr (P == Parameterization::kYPR) {
    return to_matrix(PoseYPR(Eigen::Map<const PoseYPR>(block)));
  } else if constexpr (P == Parameterization::kSE3Chart) {
    return chart_to_pose(anchor, Vec6(Eigen::Map<const Vec6>(block)));
  } else {
    static_assert(P == Parameterization::kAngleAxisAutodiff);
    Mat3 R;
    ceres::AngleAxisToRotationMatrix(block, R.data());
    PoseMat D;
    D << R, Eigen::Map<const Vec3>(block + 3);
    return D;
  }
}

#define SE3BA_INSTANTIATE_DESCRIPTOR(P)                                                           \
  template std::unique_ptr<ceres::Manifold> make_manifold_for<Parameterization::P>(UpdateSide);   \
  template void store_pose_for<Parameterization::P>(const PoseMat&, const ChartAnchor&, double*); \
  template PoseMat load_pose_for<Parameterization::P>(const double*, const ChartAnchor&);
SE3BA_INSTANTIATE_DESCRIPTOR(kSE3)
SE3BA_INSTANTIATE_DESCRIPTOR(kSE3Quat)
SE3BA_INSTANTIATE_DESCRIPTOR(kSE3Decoupled)
SE3BA_INSTANTIATE_DESCRIPTOR(kSE3Chart)
SE3BA_INSTANTIATE_DESCRIPTOR(kQuat)
SE3BA_INSTANTIATE_DESCRIPTOR(kQuatManifold)
SE3BA_INSTANTIATE_DESCRIPTOR(kYPR)
SE3BA_INSTANTIATE_DESCRIPTOR(kAngleAxisAutodiff)
#undef SE3BA_INSTANTIATE_DESCRIPTOR

// ---- names ----------------------------------------------------------------------------------

Parameterization parse_parameterization(const std::string& s) {
  for (const ParameterizationInfo& info : kParameterizations) {
    if (s == info.name) return info.id;
  }
  unknown_name(s, "parameterization", parameterization_names());
}

std::string to_string(Parameterization p) { return parameterization_info(p).name; }

std::string parameterization_names() {
  std::string names;
  for (const ParameterizationInfo& info : kParameterizations) {
    names += names.empty() ? "" : ", ";
    names += info.name;
  }
  return names;
}

std::string describe_tangent(Parameterization p, Convention c, UpdateSide update) {
  const ParameterizationInfo& info = parameterization_info(p);
  std::string text = update == UpdateSide::kRight && info.tangent_right != nullptr
                         ? info.tangent_right
                         : info.tangent_left;
  const std::string pose = c == Convention::kWorldToCamera
                               ? "T_cam_world (world-to-camera, as stored)"
                               : "T_world_cam (the camera pose, as stored)";
  const std::size_t at = text.find("%P");
  if (at != std::string::npos) text.replace(at, 2, pose);
  return text;
}

Convention parse_convention(const std::string& s) {
  return parse_name(kConventionNames, s, "convention");
}
std::string to_string(Convention c) { return name_of(kConventionNames, c); }

CameraBlock parse_camera_block(const std::string& s) {
  return parse_name(kCameraBlockNames, s, "camera block layout");
}
std::string to_string(CameraBlock b) { return name_of(kCameraBlockNames, b); }

CameraModel parse_camera_model(const std::string& s) {
  std::string valid;
  for (const CameraModelInfo& info : camera_model_infos()) {
    if (s == info.name) return info.model;
    valid += valid.empty() ? "" : ", ";
    valid += info.name;
  }
  unknown_name(s, "camera model", valid);
}
std::string to_string(CameraModel m) { return camera_model_info(m).name; }

int pose_ambient_size(Parameterization p) { return parameterization_info(p).ambient_size; }
int pose_tangent_size(Parameterization p) { return parameterization_info(p).tangent_size; }
int intrinsics_size(CameraModel m) { return camera_model_info(m).num_params; }
bool has_manifold(Parameterization p) { return parameterization_info(p).has_manifold; }
bool has_update_side(Parameterization p) { return parameterization_info(p).has_update_side; }

}  // namespace se3ba
