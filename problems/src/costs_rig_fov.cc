// The rig costs with COLMAP's FOV and THIN_PRISM_FISHEYE camera models.
#include "rig_cost.h"

namespace se3ba {
SE3BA_INSTANTIATE_RIG_COSTS(FovCameraModel)
SE3BA_INSTANTIATE_RIG_COSTS(ThinPrismFisheyeCameraModel)
}  // namespace se3ba
