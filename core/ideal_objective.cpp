#include "ideal_objective.hpp"

#include <algorithm>
#include <cmath>

#include "error.hpp"
#include "fast_trig.hpp"

namespace ringalign {

IdealObjective::IdealObjective(const FilterResponse& response, std::vector<double> startPhaseRad, double codeMax)
    : response_(response), start_(std::move(startPhaseRad)), codeMax_(codeMax) {
    const int n = response_.ringCount();
    if (static_cast<int>(start_.size()) != n)
        throw InputError(std::to_string(start_.size()) + " start phases given for " + std::to_string(n) + " rings");
    if (!(codeMax_ > 0)) throw InputError("ideal objective: the setting range must be positive");
    codes_.assign(n, 0.0);
    cos_.resize(n);
    sin_.resize(n);
    for (int i = 0; i < n; ++i) updateRing(i);
}

double IdealObjective::phaseForSetting(int ring, double setting) const {
    return start_[ring] + 2.0 * M_PI * setting / codeMax_;
}

void IdealObjective::updateRing(int ring) { sinCos(phaseForSetting(ring, codes_[ring]), sin_[ring], cos_[ring]); }

void IdealObjective::setCodes(const std::vector<double>& codes) {
    const int n = ringCount();
    if (static_cast<int>(codes.size()) != n)
        throw InputError(std::to_string(codes.size()) + " settings given for " + std::to_string(n) + " rings");
    for (int i = 0; i < n; ++i) {
        double c = std::isfinite(codes[i]) ? codes[i] : 0.0;
        if (c < 0.0 || c > codeMax_) c -= std::floor(c / codeMax_) * codeMax_;  // same phase, one period on
        c = std::clamp(c, 0.0, codeMax_);
        if (c != codes_[i]) {  // only the rings that moved need new phasors
            codes_[i] = c;
            updateRing(i);
        }
    }
}

Reading IdealObjective::evaluate() const {
    std::complex<double> d0, n0;
    response_.denominator(cos_.data(), sin_.data(), d0, n0);
    const double d2 = std::norm(d0);
    return {response_.dropNumerator() / d2, std::norm(n0) / d2};
}

Reading IdealObjective::read() {
    checkAbort();
    const Reading r = evaluate();
    recordRead(codes_, r);
    return r;
}

std::vector<Reading> IdealObjective::sweepRing(int ring, int first, int last, int step) {
    if (ring < 0 || ring >= ringCount()) throw InputError("sweep of ring " + std::to_string(ring) + ": no such ring");
    std::vector<Reading> readings;
    for (int code : sweepSettings(first, last, step)) {
        codes_[ring] = std::clamp(static_cast<double>(code), 0.0, codeMax_);
        updateRing(ring);
        readings.push_back(read());
    }
    return readings;
}

std::vector<double> IdealObjective::phasesRad() const {
    std::vector<double> phases(ringCount());
    for (int i = 0; i < ringCount(); ++i) phases[i] = phaseForSetting(i, codes_[i]);
    return phases;
}

}  // namespace ringalign
