// The autodiff baseline with the BAL model. In its own translation unit: next to the analytic
// costs, GCC's unit-growth limit stopped inlining the Jet arithmetic and the baseline ran 2×
// slower than Ceres' example.
#include "autodiff_cost.h"

namespace se3ba {
template std::unique_ptr<ceres::CostFunction> make_angle_axis_autodiff_cost<BalCameraModel>(
    const CostArgs&);
}  // namespace se3ba
