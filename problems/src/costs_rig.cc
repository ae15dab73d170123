// The rig costs with the pinhole models (and kBal's refusal).
#include "rig_cost.h"

namespace se3ba {
SE3BA_INSTANTIATE_RIG_COSTS(BalCameraModel)
SE3BA_INSTANTIATE_RIG_COSTS(PinholeCameraModel)
SE3BA_INSTANTIATE_RIG_COSTS(SimplePinholeCameraModel)
}  // namespace se3ba
