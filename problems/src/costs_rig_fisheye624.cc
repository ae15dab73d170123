// The rig costs with COLMAP's RAD_TAN_THIN_PRISM_FISHEYE camera model.
#include "rig_cost.h"

namespace se3ba {
SE3BA_INSTANTIATE_RIG_COSTS(RadTanThinPrismFisheyeCameraModel)
}  // namespace se3ba
