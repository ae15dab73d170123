// The se3ba version and the git commit it was built from (for reports).
#pragma once

namespace se3ba {

const char* version();     // e.g. "0.1.0"
const char* git_commit();  // short hash at build time ("+dirty": uncommitted changes), or "unknown"

}  // namespace se3ba
