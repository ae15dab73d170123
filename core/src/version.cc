#include "se3ba/core/version.h"

namespace se3ba {

const char* version() { return SE3BA_VERSION_STRING; }

}  // namespace se3ba
