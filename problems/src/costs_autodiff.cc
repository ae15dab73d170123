#include "se3ba/problems/costs.h"

namespace se3ba {

std::unique_ptr<ceres::CostFunction> make_angle_axis_autodiff_cost(Convention convention,
                                                                   CameraBlock camera_block,
                                                                   const Vec2& observed) {
  constexpr Convention kW = Convention::kWorldToCamera, kP = Convention::kCameraPose;
  if (camera_block == CameraBlock::kJoint) {
    return convention == kW ? BalAngleAxisError<kW, CameraBlock::kJoint>::create(observed)
                            : BalAngleAxisError<kP, CameraBlock::kJoint>::create(observed);
  }
  return convention == kW ? BalAngleAxisError<kW, CameraBlock::kSplit>::create(observed)
                          : BalAngleAxisError<kP, CameraBlock::kSplit>::create(observed);
}

}  // namespace se3ba
