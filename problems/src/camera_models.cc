#include "se3ba/problems/camera_models.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

#include "se3ba/core/errors.h"

namespace se3ba {
namespace {

template <class M>
CameraModelInfo info_of() {
  return {M::kModel,
          M::kName,
          M::kColmapId,
          M::kColmapName,
          M::kNumParams,
          {M::kParamNames.begin(), M::kParamNames.end()},
          {M::kFocal.begin(), M::kFocal.end()},
          {M::kPrincipalPoint.begin(), M::kPrincipalPoint.end()},
          {M::kExtra.begin(), M::kExtra.end()}};
}

std::vector<CameraModelInfo> make_infos() {
  std::vector<CameraModelInfo> infos;
  for (int i = 0; i < kNumCameraModels; ++i) {
    infos.push_back(visit_camera_model(static_cast<CameraModel>(i),
                                       [](auto m) { return info_of<decltype(m)>(); }));
  }
  return infos;
}

std::string join_param_names(const CameraModelInfo& info) {
  std::string s;
  for (const std::string& n : info.param_names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

}  // namespace

const std::vector<CameraModelInfo>& camera_model_infos() {
  static const std::vector<CameraModelInfo> infos = make_infos();
  return infos;
}

const CameraModelInfo& camera_model_info(CameraModel model) {
  const int i = static_cast<int>(model);
  if (i < 0 || i >= kNumCameraModels) {
    throw std::invalid_argument("camera_model_info: not a CameraModel value " + std::to_string(i));
  }
  return camera_model_infos()[i];
}

std::optional<CameraModel> camera_model_from_colmap_id(int id) {
  if (id < 0) return std::nullopt;
  for (const CameraModelInfo& info : camera_model_infos()) {
    if (info.colmap_id == id) return info.model;
  }
  return std::nullopt;
}

std::optional<CameraModel> camera_model_from_colmap_name(const std::string& name) {
  for (const CameraModelInfo& info : camera_model_infos()) {
    if (info.colmap_name != nullptr && name == info.colmap_name) return info.model;
  }
  return std::nullopt;
}

namespace {

// The COLMAP models se3ba supports, by COLMAP id, as "a, b, c" of name_of(info).
template <class NameOf>
std::string colmap_models_by_id(NameOf name_of) {
  std::vector<std::pair<int, const char*>> models;
  for (const CameraModelInfo& info : camera_model_infos()) {
    if (info.colmap_name != nullptr) models.emplace_back(info.colmap_id, name_of(info));
  }
  std::sort(models.begin(), models.end());
  std::string s;
  for (const auto& [id, name] : models) s += (s.empty() ? "" : ", ") + std::string(name);
  return s;
}

}  // namespace

std::string supported_colmap_camera_models() {
  return colmap_models_by_id([](const CameraModelInfo& info) { return info.colmap_name; });
}

std::string supported_colmap_camera_model_names() {
  return colmap_models_by_id([](const CameraModelInfo& info) { return info.name; });
}

void check_camera_params(CameraModel model, const double* params, int num_params,
                         const std::string& what) {
  const CameraModelInfo& info = camera_model_info(model);
  if (num_params != info.num_params || (num_params > 0 && params == nullptr)) {
    throw InvalidValueError(what + ": camera model " + info.name + " expects " +
                            std::to_string(info.num_params) + " parameters (" +
                            join_param_names(info) + "), got " + std::to_string(num_params));
  }
  for (int i = 0; i < num_params; ++i) {
    if (!std::isfinite(params[i])) {
      std::ostringstream os;
      os << what << ": camera parameter " << info.param_names[i] << " = " << params[i]
         << " is not finite";
      throw InvalidValueError(os.str());
    }
  }
  for (int i : info.focal) {
    if (!(params[i] > 0.0)) {
      std::ostringstream os;
      os.precision(17);
      os << what << ": focal length " << info.param_names[i] << " = " << params[i]
         << " must be > 0";
      throw InvalidValueError(os.str());
    }
  }
}

}  // namespace se3ba
