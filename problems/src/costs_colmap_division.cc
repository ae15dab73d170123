// The analytic costs with COLMAP's SIMPLE_DIVISION, DIVISION and EUCM camera models.
#include "cost_instantiation.h"

namespace se3ba {
SE3BA_INSTANTIATE_COSTS(SimpleDivisionCameraModel)
SE3BA_INSTANTIATE_COSTS(DivisionCameraModel)
SE3BA_INSTANTIATE_COSTS(EucmCameraModel)
}  // namespace se3ba
