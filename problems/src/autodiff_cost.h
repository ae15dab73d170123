// AngleAxisError<M, C, B>::create for a runtime convention and layout (private to problems/src;
// instantiated per camera model in costs_autodiff*.cc).
#pragma once

#include "se3ba/problems/costs.h"

namespace se3ba {

template <class M>
std::unique_ptr<ceres::CostFunction> make_angle_axis_autodiff_cost(const CostArgs& args) {
  constexpr Convention kW = Convention::kWorldToCamera, kP = Convention::kCameraPose;
  constexpr CameraBlock kJ = CameraBlock::kJoint, kS = CameraBlock::kSplit;
  if (args.camera_block == kJ) {
    return args.convention == kW ? AngleAxisError<M, kW, kJ>::create(args.observed)
                                 : AngleAxisError<M, kP, kJ>::create(args.observed);
  }
  return args.convention == kW ? AngleAxisError<M, kW, kS>::create(args.observed)
                               : AngleAxisError<M, kP, kS>::create(args.observed);
}

}  // namespace se3ba
