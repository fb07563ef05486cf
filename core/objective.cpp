#include "objective.hpp"

#include <cstdlib>

#include "error.hpp"

namespace ringalign {

std::vector<int> Objective::sweepSettings(int first, int last, int step) {
    if (step < 1) throw InputError("sweep step must be at least 1, not " + std::to_string(step));
    const int direction = last >= first ? 1 : -1;
    const int count = std::abs(last - first) / step + 1;
    std::vector<int> settings(count);
    for (int k = 0; k < count; ++k) settings[k] = first + direction * step * k;
    return settings;
}

std::vector<Reading> Objective::sweepRing(int ring, int first, int last, int step) {
    std::vector<Reading> readings;
    std::vector<double> settings = codes();
    for (int code : sweepSettings(first, last, step)) {
        settings[ring] = code;
        setCodes(settings);
        readings.push_back(read());
    }
    return readings;
}

}  // namespace ringalign
