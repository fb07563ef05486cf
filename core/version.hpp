#pragma once
// The version of RingAlign that is running, for the records it writes (sessions).

namespace ringalign {

// The project's version, e.g. "0.1.0" (CMake's PROJECT_VERSION).
const char* softwareVersion();

}  // namespace ringalign
