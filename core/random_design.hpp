#pragma once
// Random filter designs for studies: a specification drawn from realistic
// ranges, synthesized (filter_synthesis.hpp), drawn again while it cannot be
// met. Reproducible from the seed alone. The ranges and why are in
// docs/filter-synthesis.md.
#include <cstdint>
#include <string>

#include "filter_synthesis.hpp"

namespace ringalign {

struct RandomDesignRanges {
    int minRings = 2, maxRings = 12;      // order, uniform
    double chebyshevFraction = 0.3;       // the rest Butterworth
    double minRippleDb = 0.01, maxRippleDb = 0.5;        // Chebyshev, log-uniform
    double minBandwidthFraction = 0.03, maxBandwidthFraction = 0.20;  // 3 dB band / FSR, log-uniform
    double minFsrNm = 1.5, maxFsrNm = 20.0;               // ring length from it, log-uniform
    double minLossDbPerCm = 1.0, maxLossDbPerCm = 30.0;   // log-uniform
    // A design that loses more than this at its peak is not one anybody
    // builds: drawn again.
    double minInsertionLossDb = -10.0;
    // Flat: Butterworth, or Chebyshev with at most this ripple, and in both all
    // rings on resonance a strict local maximum of the drop (even-order
    // Chebyshev designs dip there, so they are rippled whatever their ripple).
    double flatRippleDb = 0.05;

    void validate() const;  // throws InputError naming the field
};

struct RandomDesign {
    DesignSpec spec;            // what was asked
    FilterDesign design;        // synthesized, named "random-<seed>"
    PassbandMetrics achieved;   // its spectrum's figures
    bool flat = true;           // see RandomDesignRanges::flatRippleDb
    int draws = 1;              // specifications drawn until one was met
};

// The order is drawn once (so orders stay uniform); the other parameters are
// drawn again, deterministically, until the synthesis meets them.
// Throws InputError for bad ranges or if 200 draws all fail.
RandomDesign randomDesign(std::uint64_t seed, const RandomDesignRanges& ranges = {});
RandomDesign randomDesign(std::uint64_t seed, int minRings, int maxRings);

}  // namespace ringalign
