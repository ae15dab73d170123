// The analytic costs with COLMAP's SIMPLE_FISHEYE and FISHEYE camera models.
#include "cost_instantiation.h"

namespace se3ba {
SE3BA_INSTANTIATE_COSTS(SimpleFisheyeCameraModel)
SE3BA_INSTANTIATE_COSTS(FisheyeCameraModel)
}  // namespace se3ba
