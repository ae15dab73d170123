// The analytic costs with COLMAP's FOV and THIN_PRISM_FISHEYE camera models.
#include "cost_instantiation.h"

namespace se3ba {
SE3BA_INSTANTIATE_COSTS(FovCameraModel)
SE3BA_INSTANTIATE_COSTS(ThinPrismFisheyeCameraModel)
}  // namespace se3ba
