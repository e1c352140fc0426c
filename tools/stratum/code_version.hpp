#pragma once
// The code version of this build (issue 7: checkpoints record it, a restart compares it): the
// project version, the git commit and "-modified" for uncommitted changes to tracked files, e.g.
// "0.1.0+git.41e0b05e1a2b-modified" (cmake/code_version.cmake, regenerated at every build). Two
// builds with different uncommitted changes of the same commit read the same.
#include <string>

namespace stratum::driver {

const std::string& code_version();

} // namespace stratum::driver
