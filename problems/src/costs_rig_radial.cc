// The rig costs with COLMAP's SIMPLE_RADIAL, RADIAL and OPENCV camera models.
#include "rig_cost.h"

namespace se3ba {
SE3BA_INSTANTIATE_RIG_COSTS(SimpleRadialCameraModel)
SE3BA_INSTANTIATE_RIG_COSTS(RadialCameraModel)
SE3BA_INSTANTIATE_RIG_COSTS(OpenCVCameraModel)
}  // namespace se3ba
