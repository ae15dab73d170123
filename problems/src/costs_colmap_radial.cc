// The analytic costs with COLMAP's SIMPLE_PINHOLE, SIMPLE_RADIAL and RADIAL camera models.
#include "cost_instantiation.h"

namespace se3ba {
SE3BA_INSTANTIATE_COSTS(SimplePinholeCameraModel)
SE3BA_INSTANTIATE_COSTS(SimpleRadialCameraModel)
SE3BA_INSTANTIATE_COSTS(RadialCameraModel)
}  // namespace se3ba
