// The analytic costs with COLMAP's SIMPLE_RADIAL_FISHEYE and RADIAL_FISHEYE camera models.
#include "cost_instantiation.h"

namespace se3ba {
SE3BA_INSTANTIATE_COSTS(SimpleRadialFisheyeCameraModel)
SE3BA_INSTANTIATE_COSTS(RadialFisheyeCameraModel)
}  // namespace se3ba
