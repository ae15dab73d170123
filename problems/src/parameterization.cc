#include "se3ba/problems/parameterization.h"

#include <array>
#include <utility>

#include "se3ba/core/errors.h"

namespace se3ba {
namespace {

constexpr std::array<std::pair<Parameterization, const char*>, 8> kParameterizationNames = {{
    {Parameterization::kSE3, "se3"},
    {Parameterization::kSE3Quat, "se3_quat"},
    {Parameterization::kSE3Decoupled, "se3_decoupled"},
    {Parameterization::kSE3Chart, "se3_chart"},
    {Parameterization::kQuat, "quat"},
    {Parameterization::kQuatManifold, "quat_manifold"},
    {Parameterization::kYPR, "ypr"},
    {Parameterization::kAngleAxisAutodiff, "angle_axis_autodiff"},
}};

constexpr std::array<std::pair<Convention, const char*>, 2> kConventionNames = {{
    {Convention::kWorldToCamera, "world-to-camera"},
    {Convention::kCameraPose, "camera-pose"},
}};

constexpr std::array<std::pair<CameraBlock, const char*>, 2> kCameraBlockNames = {{
    {CameraBlock::kJoint, "joint"},
    {CameraBlock::kSplit, "split"},
}};

constexpr std::array<std::pair<CameraModel, const char*>, 2> kCameraModelNames = {{
    {CameraModel::kBal, "bal"},
    {CameraModel::kPinhole, "pinhole"},
}};

template <typename E, size_t N>
E parse_name(const std::array<std::pair<E, const char*>, N>& names, const std::string& s,
             const char* what) {
  std::string valid;
  for (const auto& [value, name] : names) {
    if (s == name) return value;
    valid += valid.empty() ? "" : ", ";
    valid += name;
  }
  throw InvalidValueError("unknown " + std::string(what) + " '" + s +
                          "'; expected one of: " + valid);
}

template <typename E, size_t N>
std::string name_of(const std::array<std::pair<E, const char*>, N>& names, E value) {
  for (const auto& [v, name] : names) {
    if (v == value) return name;
  }
  return "unknown";
}

}  // namespace

Parameterization parse_parameterization(const std::string& s) {
  return parse_name(kParameterizationNames, s, "parameterization");
}
std::string to_string(Parameterization p) { return name_of(kParameterizationNames, p); }

Convention parse_convention(const std::string& s) {
  return parse_name(kConventionNames, s, "convention");
}
std::string to_string(Convention c) { return name_of(kConventionNames, c); }

CameraBlock parse_camera_block(const std::string& s) {
  return parse_name(kCameraBlockNames, s, "camera block layout");
}
std::string to_string(CameraBlock b) { return name_of(kCameraBlockNames, b); }

CameraModel parse_camera_model(const std::string& s) {
  return parse_name(kCameraModelNames, s, "camera model");
}
std::string to_string(CameraModel m) { return name_of(kCameraModelNames, m); }

int pose_ambient_size(Parameterization p) {
  switch (p) {
    case Parameterization::kSE3:
    case Parameterization::kSE3Decoupled:
      return 12;
    case Parameterization::kSE3Quat:
    case Parameterization::kQuat:
    case Parameterization::kQuatManifold:
      return 7;
    case Parameterization::kSE3Chart:
    case Parameterization::kYPR:
    case Parameterization::kAngleAxisAutodiff:
      return 6;
  }
  return 0;
}

int pose_tangent_size(Parameterization p) { return p == Parameterization::kQuat ? 7 : 6; }

int intrinsics_size(CameraModel m) { return m == CameraModel::kPinhole ? 4 : 3; }

bool has_manifold(Parameterization p) {
  return has_update_side(p) || p == Parameterization::kQuatManifold;
}

bool has_update_side(Parameterization p) {
  return p == Parameterization::kSE3 || p == Parameterization::kSE3Quat ||
         p == Parameterization::kSE3Decoupled;
}

}  // namespace se3ba
