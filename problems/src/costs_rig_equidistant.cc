// The rig costs with COLMAP's SIMPLE_FISHEYE and FISHEYE camera models.
#include "rig_cost.h"

namespace se3ba {
SE3BA_INSTANTIATE_RIG_COSTS(SimpleFisheyeCameraModel)
SE3BA_INSTANTIATE_RIG_COSTS(FisheyeCameraModel)
}  // namespace se3ba
