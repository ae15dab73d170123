// The cost factories: runtime (parameterization, convention, camera model, layout) → the
// composed cost. Evaluate is instantiated in costs_*.cc, the autodiff baseline in
// costs_autodiff*.cc.
#include "se3ba/problems/costs.h"

namespace se3ba {

// costs_autodiff*.cc
template <class M>
std::unique_ptr<ceres::CostFunction> make_angle_axis_autodiff_cost(const CostArgs& args);

// costs_rig*.cc
template <Parameterization P, class M>
std::unique_ptr<ceres::CostFunction> make_rig_cost_with(const CostArgs& args);

template <Parameterization P>
std::unique_ptr<ceres::CostFunction> make_cost_for(const CostArgs& args) {
  return visit_camera_model(
      args.camera_model, [&](auto camera_model) -> std::unique_ptr<ceres::CostFunction> {
        using M = decltype(camera_model);
        if (args.rig) return make_rig_cost_with<P, M>(args);
        if constexpr (P == Parameterization::kAngleAxisAutodiff) {
          return make_angle_axis_autodiff_cost<M>(args);
        } else {
          constexpr Convention kW = Convention::kWorldToCamera, kP = Convention::kCameraPose;
          constexpr CameraBlock kJ = CameraBlock::kJoint, kS = CameraBlock::kSplit;
          const bool world_to_camera = args.convention == kW;
          if (args.camera_block == kJ) {
            if (world_to_camera) {
              return std::make_unique<ReprojectionCostOf<P, kW, M, kJ>>(args.observed, args.anchor,
                                                                        args.cached);
            }
            return std::make_unique<ReprojectionCostOf<P, kP, M, kJ>>(args.observed, args.anchor,
                                                                      args.cached);
          }
          if (world_to_camera) {
            return std::make_unique<ReprojectionCostOf<P, kW, M, kS>>(args.observed, args.anchor,
                                                                      args.cached);
          }
          return std::make_unique<ReprojectionCostOf<P, kP, M, kS>>(args.observed, args.anchor,
                                                                    args.cached);
        }
      });
}

template std::unique_ptr<ceres::CostFunction> make_cost_for<Parameterization::kSE3>(
    const CostArgs&);
template std::unique_ptr<ceres::CostFunction> make_cost_for<Parameterization::kSE3Quat>(
    const CostArgs&);
template std::unique_ptr<ceres::CostFunction> make_cost_for<Parameterization::kSE3Decoupled>(
    const CostArgs&);
template std::unique_ptr<ceres::CostFunction> make_cost_for<Parameterization::kSE3Chart>(
    const CostArgs&);
template std::unique_ptr<ceres::CostFunction> make_cost_for<Parameterization::kQuat>(
    const CostArgs&);
template std::unique_ptr<ceres::CostFunction> make_cost_for<Parameterization::kQuatManifold>(
    const CostArgs&);
template std::unique_ptr<ceres::CostFunction> make_cost_for<Parameterization::kYPR>(
    const CostArgs&);
template std::unique_ptr<ceres::CostFunction> make_cost_for<Parameterization::kAngleAxisAutodiff>(
    const CostArgs&);

std::unique_ptr<ceres::CostFunction> make_reprojection_cost(Parameterization parameterization,
                                                            const CostArgs& args) {
  return parameterization_info(parameterization).make_cost(args);
}

std::unique_ptr<ceres::CostFunction> make_reprojection_cost(Parameterization parameterization,
                                                            Convention convention,
                                                            CameraModel camera_model,
                                                            const Vec2& observed,
                                                            CameraBlock camera_block) {
  CostArgs args;
  args.convention = convention;
  args.camera_model = camera_model;
  args.camera_block = camera_block;
  args.observed = observed;
  return make_reprojection_cost(parameterization, args);
}

std::unique_ptr<ceres::CostFunction> make_chart_reprojection_cost(
    Convention convention, CameraModel camera_model, const Vec2& observed, CameraBlock camera_block,
    const ChartAnchor* anchor, const ChartPoint* cached) {
  CostArgs args;
  args.convention = convention;
  args.camera_model = camera_model;
  args.camera_block = camera_block;
  args.observed = observed;
  args.anchor = anchor;
  args.cached = cached;
  return make_reprojection_cost(Parameterization::kSE3Chart, args);
}

}  // namespace se3ba
