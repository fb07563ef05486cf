#pragma once
// Checks on FastOptions (alignment.hpp) before a run, as alignPaper checks its own.
#include <vector>

#include "alignment.hpp"

namespace ringalign {

// Throws InputError naming the first option out of its range, or start
// settings that do not give one per ring.
void validateFastOptions(const FastOptions& options, int ringCount, const std::vector<double>& startCodes);

}  // namespace ringalign
