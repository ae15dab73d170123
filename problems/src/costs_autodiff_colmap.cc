// The autodiff baseline with the pinhole and COLMAP camera models (Ceres autodiff of the same
// model the analytic costs implement: the reference of their speed figures).
#include "autodiff_cost.h"

namespace se3ba {
template std::unique_ptr<ceres::CostFunction> make_angle_axis_autodiff_cost<PinholeCameraModel>(
    const CostArgs&);
template std::unique_ptr<ceres::CostFunction>
make_angle_axis_autodiff_cost<SimplePinholeCameraModel>(const CostArgs&);
template std::unique_ptr<ceres::CostFunction>
make_angle_axis_autodiff_cost<SimpleRadialCameraModel>(const CostArgs&);
template std::unique_ptr<ceres::CostFunction> make_angle_axis_autodiff_cost<RadialCameraModel>(
    const CostArgs&);
template std::unique_ptr<ceres::CostFunction> make_angle_axis_autodiff_cost<OpenCVCameraModel>(
    const CostArgs&);
template std::unique_ptr<ceres::CostFunction>
make_angle_axis_autodiff_cost<OpenCVFisheyeCameraModel>(const CostArgs&);
template std::unique_ptr<ceres::CostFunction> make_angle_axis_autodiff_cost<FullOpenCVCameraModel>(
    const CostArgs&);
template std::unique_ptr<ceres::CostFunction> make_angle_axis_autodiff_cost<FovCameraModel>(
    const CostArgs&);
template std::unique_ptr<ceres::CostFunction>
make_angle_axis_autodiff_cost<SimpleRadialFisheyeCameraModel>(const CostArgs&);
template std::unique_ptr<ceres::CostFunction>
make_angle_axis_autodiff_cost<RadialFisheyeCameraModel>(const CostArgs&);
template std::unique_ptr<ceres::CostFunction>
make_angle_axis_autodiff_cost<ThinPrismFisheyeCameraModel>(const CostArgs&);
template std::unique_ptr<ceres::CostFunction>
make_angle_axis_autodiff_cost<RadTanThinPrismFisheyeCameraModel>(const CostArgs&);
template std::unique_ptr<ceres::CostFunction>
make_angle_axis_autodiff_cost<SimpleDivisionCameraModel>(const CostArgs&);
template std::unique_ptr<ceres::CostFunction> make_angle_axis_autodiff_cost<DivisionCameraModel>(
    const CostArgs&);
template std::unique_ptr<ceres::CostFunction>
make_angle_axis_autodiff_cost<SimpleFisheyeCameraModel>(const CostArgs&);
template std::unique_ptr<ceres::CostFunction> make_angle_axis_autodiff_cost<FisheyeCameraModel>(
    const CostArgs&);
template std::unique_ptr<ceres::CostFunction> make_angle_axis_autodiff_cost<EucmCameraModel>(
    const CostArgs&);
}  // namespace se3ba
