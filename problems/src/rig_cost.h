// RigReprojectionCostOf<P, C, M>::Evaluate and the rig cost factory make_rig_cost_for<P> (private
// to problems/src; instantiated per camera model in costs_rig*.cc, apart from the single-image
// costs so that their translation units stay as GCC inlines them).
#pragma once

#include <type_traits>

#include "reprojection.h"
#include "se3ba/core/errors.h"
#include "se3ba/problems/costs.h"

namespace se3ba {

template <Parameterization P, Convention C, class M>
bool RigReprojectionCostOf<P, C, M>::Evaluate(double const* const* parameters, double* residuals,
                                              double** jacobians) const {
  using Pose = typename reprojection::PoseModelOf<P, C>::type;
  Pose sensor, frame;
  if constexpr (P == Parameterization::kSE3Chart) {
    sensor.anchor = &sensor_.anchor();
    sensor.cached = sensor_.cached();
    frame.anchor = &frame_.anchor();
    frame.cached = frame_.cached();
  }
  return reprojection::evaluate_rig_reprojection<Pose, M>(observed_, parameters, residuals,
                                                          jacobians, sensor, frame);
}

// The rig cost of parameterization P with camera model M, for the runtime convention.
template <Parameterization P, class M>
std::unique_ptr<ceres::CostFunction> make_rig_cost_with(const CostArgs& args) {
  constexpr Convention kW = Convention::kWorldToCamera, kP = Convention::kCameraPose;
  if constexpr (std::is_same_v<M, BalCameraModel>) {
    throw InvalidValueError("a rig's images take a COLMAP camera model, not bal");
  } else if constexpr (P == Parameterization::kAngleAxisAutodiff) {
    return args.convention == kW ? RigAngleAxisError<M, kW>::create(args.observed)
                                 : RigAngleAxisError<M, kP>::create(args.observed);
  } else {
    if (args.convention == kW) {
      return std::make_unique<RigReprojectionCostOf<P, kW, M>>(
          args.observed, args.anchor, args.cached, args.sensor_anchor, args.sensor_cached);
    }
    return std::make_unique<RigReprojectionCostOf<P, kP, M>>(
        args.observed, args.anchor, args.cached, args.sensor_anchor, args.sensor_cached);
  }
}

}  // namespace se3ba

// make_rig_cost_with for every parameterization with camera model M.
#define SE3BA_INSTANTIATE_RIG_COSTS_P(P, M)                                                 \
  template std::unique_ptr<ceres::CostFunction> make_rig_cost_with<Parameterization::P, M>( \
      const CostArgs&);
#define SE3BA_INSTANTIATE_RIG_COSTS(M)            \
  SE3BA_INSTANTIATE_RIG_COSTS_P(kSE3, M)          \
  SE3BA_INSTANTIATE_RIG_COSTS_P(kSE3Quat, M)      \
  SE3BA_INSTANTIATE_RIG_COSTS_P(kSE3Decoupled, M) \
  SE3BA_INSTANTIATE_RIG_COSTS_P(kSE3Chart, M)     \
  SE3BA_INSTANTIATE_RIG_COSTS_P(kQuat, M)         \
  SE3BA_INSTANTIATE_RIG_COSTS_P(kQuatManifold, M) \
  SE3BA_INSTANTIATE_RIG_COSTS_P(kYPR, M)          \
  SE3BA_INSTANTIATE_RIG_COSTS_P(kAngleAxisAutodiff, M)
