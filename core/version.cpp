#include "version.hpp"

namespace ringalign {

const char* softwareVersion() { return RINGALIGN_CORE_VERSION; }

}  // namespace ringalign
