// The analytic costs with the BAL and pinhole camera models.
#include "cost_instantiation.h"

namespace se3ba {
SE3BA_INSTANTIATE_COSTS(BalCameraModel)
SE3BA_INSTANTIATE_COSTS(PinholeCameraModel)
}  // namespace se3ba
