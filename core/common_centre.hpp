#pragma once
// Centring a passband on the target along the common mode (every ring's phase
// moved alike, as a change of wavelength does). A flat passband's drop at the
// target hardly changes along it, so a ring-by-ring polish leaves a common
// error where it finds it; the band's edges do show it. The drop is even in
// the ring phases, so a centred filter reads the same with every ring moved
// by +w as by -w, and the design's drop along the common mode turns the
// readings into how far the filter is from its centre.
#include <vector>

#include "filter_response.hpp"

namespace ringalign {

// The filter's common offset e (rad) from its centre, found from two edge
// probes whose shifts per ring (rounded to codes, through the crosstalk) the
// heater calibration gives as up[i] and down[i], and the scale k by which the
// calibration's phases are wrong along the common mode (the rings really
// move by k up[i]). A filter found at e is centred by moving every ring by -e.
struct CommonOffset {
    double offsetRad = 0;
    double probeScale = 1;
    // false: no offset and scale in range give these readings (a filter not
    // near its passband's top, or not this design); the figures are then the
    // nearest ends and mean nothing
    bool explained = false;
};

// From the probes' readings alone, given the scale: e such that the design,
// with every ring at e + k up[i] and then at e + k down[i], reads
// log(drop up / drop down) = balance. The root nearest 0 within
// [-limitRad, limitRad]; the end the balance points to when there is none.
double commonOffsetFromBalance(const FilterResponse& response, const std::vector<double>& upShiftRad,
                               const std::vector<double>& downShiftRad, double balance, double limitRad,
                               double probeScale = 1);

// With the setting's own reading too (the readings as ratios to it): both
// the offset and the scale, the scale from how far the probes fell, in
// [0.25, 4] (CommonOffset::explained says whether both were found there).
CommonOffset commonOffsetFromEdges(const FilterResponse& response, const std::vector<double>& upShiftRad,
                                   const std::vector<double>& downShiftRad, double upOverCentre, double downOverCentre,
                                   double limitRad);

}  // namespace ringalign
