#include "se3ba/core/version.h"

namespace se3ba {

const char* version() { return SE3BA_VERSION_STRING; }
const char* git_commit() { return SE3BA_GIT_COMMIT; }

}  // namespace se3ba
