// The rig costs with COLMAP's SIMPLE_DIVISION, DIVISION and EUCM camera models.
#include "rig_cost.h"

namespace se3ba {
SE3BA_INSTANTIATE_RIG_COSTS(SimpleDivisionCameraModel)
SE3BA_INSTANTIATE_RIG_COSTS(DivisionCameraModel)
SE3BA_INSTANTIATE_RIG_COSTS(EucmCameraModel)
}  // namespace se3ba
