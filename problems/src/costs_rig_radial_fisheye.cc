// The rig costs with COLMAP's SIMPLE_RADIAL_FISHEYE and RADIAL_FISHEYE camera models.
#include "rig_cost.h"

namespace se3ba {
SE3BA_INSTANTIATE_RIG_COSTS(SimpleRadialFisheyeCameraModel)
SE3BA_INSTANTIATE_RIG_COSTS(RadialFisheyeCameraModel)
}  // namespace se3ba
