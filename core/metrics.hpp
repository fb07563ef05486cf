#pragma once
#include <cmath>
#include <limits>
#include <string>

#include <nlohmann/json.hpp>

#include "spectrum.hpp"

namespace ringalign {

// Passband figures of a drop/through spectrum. A figure that the spectrum
// does not determine (band edge outside the range, a single passband for the
// FSR) is NaN and is written as null in JSON.
//
// Definitions, chosen to hold on measured, noisy spectra as well:
// - passband: the contiguous run of samples within 3 dB of the highest drop
//   reading, runs closer than their own width merged (noise can split a flat
//   top). With a reference wavelength, the passband nearest to it.
// - insertion loss: the passband's peak drop transmission in dB (negative).
// - 1 dB / 3 dB bandwidth: distance between the first crossings of
//   peak - 1 dB / peak - 3 dB walking out from the peak, edges interpolated
//   linearly between samples.
// - centre: the middle of the 3 dB band.
// - FSR: distance from this passband's centre to the neighbouring passbands'
//   centres (mean of both sides when both are in range).
// - ripple: peak-to-peak drop variation inside the 1 dB band, between its
//   outermost local maxima (the roll-off towards the band edges is not ripple).
// - through extinction: highest through reading minus the through reading at
//   the centre (positive dB).
struct PassbandMetrics {
    static constexpr double none = std::numeric_limits<double>::quiet_NaN();
    double centerNm = none;
    double insertionLossDb = none;
    double fsrNm = none;
    double bw1dbNm = none;
    double bw3dbNm = none;
    double rippleDb = none;
    double thruExtinctionDb = none;
    // The interpolated crossings the bandwidths are measured between (plot
    // markers; not in metricsJson, whose keys stay those of spectrum --json).
    double edge1dbLowNm = none, edge1dbHighNm = none;
    double edge3dbLowNm = none, edge3dbHighNm = none;
};

PassbandMetrics measurePassband(const Spectrum& spectrum,
                                double referenceNm = std::numeric_limits<double>::quiet_NaN());

// The keys of `ringalign spectrum --json`: center_nm, insertion_loss_db, fsr_nm,
// bw_1db_nm, bw_3db_nm, ripple_db, thru_extinction_db.
nlohmann::json metricsJson(const PassbandMetrics& metrics);
std::string metricsToJson(const PassbandMetrics& metrics, int indent = -1);

}  // namespace ringalign
