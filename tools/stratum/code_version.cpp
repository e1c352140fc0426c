// The one source that includes the generated version header, so that a new commit recompiles
// only this file (code_version.hpp).
#include "code_version.hpp"

#include "stratum_code_version.h"

namespace stratum::driver {

const std::string& code_version() {
  static const std::string v = STRATUM_CODE_VERSION;
  return v;
}

} // namespace stratum::driver
