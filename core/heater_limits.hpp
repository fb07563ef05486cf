#pragma once
// Why an alignment could not succeed under a heater voltage limit, computed
// from the heater calibration: a ring whose heater, held at or below the
// limit, reaches less than one FSR of phase, and which the run left pressed
// against an end of that range (its resonance lies in the part the limit
// cuts off). Pure: the calibration, the limit and the final voltages in.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "calibration.hpp"

namespace ringalign {

struct HeaterLimit {
    int ring = 0;               // 0-based
    double limitV = 0;          // the configured limit
    double fsrFractionLeft = 0; // of one FSR the ring's own heater reaches within the limit
    double fullFsrV = 0;        // the voltage its heater needs for one whole FSR (its v2pi)
    double fullFsrUncertaintyV = -1;  // 1 sigma, from a measured calibration; < 0: not known
    bool atLimit = true;        // the run left it at the limit (false: at 0 V, its resonance just below)
    // How its v2pi was known: a bound or borrowed value makes the figures a bound or an estimate.
    V2piBasis basis = V2piBasis::Measured;

    std::string message() const;  // "ring 3: its resonance lies beyond the 2.00 V limit, ..."
    // ring (1-based, as messages name it), limit_v, fsr_fraction_left, full_fsr_v, at, v2pi_basis
    nlohmann::json toJson() const;
};

struct HeaterLimitInputs {
    Calibration calibration;        // each heater's v2pi (the crosstalk is not needed)
    double limitV = 0;              // the configured limit (Station::voltageLimitV)
    std::vector<double> voltagesV;  // N: the heater voltages the run ended at
    double codeStepV = 0;           // the voltage one code adds: "at an end" is the top or bottom two codes
};

// The rings the limit keeps from resonance; empty when the calibration is
// missing or every ring reaches a whole FSR within the limit.
std::vector<HeaterLimit> heaterLimits(const HeaterLimitInputs& inputs);

}  // namespace ringalign
