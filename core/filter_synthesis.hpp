#pragma once
// Series-coupled ring filters from a specification: the coupled-resonator
// synthesis of Little et al. (J. Lightwave Technol. 15, 998, 1997) and Madsen
// & Zhao (Optical Filter Design and Analysis, 1999) from the low-pass
// prototype, refined numerically against the exact response so that the
// design's own computed spectrum meets the specification.
// The method is written up in docs/filter-synthesis.md.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "filter_design.hpp"
#include "metrics.hpp"

namespace ringalign {

enum class ResponseShape { Butterworth, Chebyshev };
ResponseShape responseShapeFromName(const std::string& name);  // "butterworth" | "chebyshev"; throws InputError
std::string responseShapeName(ResponseShape shape);

// What the user asks for. Exactly one of fsrNm and ringLengthUm is > 0.
// Waveguide defaults are the paper's (Mak et al. 2015) so that synthesized
// designs sit beside the shipped paper5 and tworing designs and the simulated
// chips made from them; the loss default is a typical silicon wire's.
struct DesignSpec {
    std::string name;
    int rings = 5;                        // 1..16
    ResponseShape response = ResponseShape::Butterworth;
    double rippleDb = 0.1;                // Chebyshev passband ripple, (0, 1]
    double bandwidth3dbNm = 0;            // 3 dB band of the drop port
    double fsrNm = 0;                     // or
    double ringLengthUm = 0;
    double lossDbPerCm = 2.0;
    double lambda0Nm = 1550.0;
    double neff = 2.524;
    double ng = 3.671;

    // Throws InputError naming the first bad field.
    void validate() const;
    // The ripple the design must show: rippleDb for Chebyshev, 0 for Butterworth.
    double targetRippleDb() const { return response == ResponseShape::Chebyshev ? rippleDb : 0.0; }
};

// How close the design's spectrum must come to the specification.
struct SynthesisTolerances {
    double bandwidthFraction = 0.05;  // |bw3 / spec - 1|
    double rippleDb = 0.05;           // |ripple - spec|
    double fsrFraction = 0.02;        // |fsr / spec - 1|
};

struct SynthesisResult {
    FilterDesign design;
    std::vector<double> prototypeG;   // g0 .. g_{N+1} of the low-pass prototype
    std::vector<double> initialKappa; // the closed-form couplings before refinement
    PassbandMetrics achieved;         // the design's own spectrum, as `ringalign spectrum` measures it
    double targetFsrNm = 0;
    bool met = false;
    std::string reason;               // why not, when !met

    // {"met", "reason", "design": {...design file keys}, "achieved": {...spectrum --json keys},
    //  "prototype_g", "initial_kappa"}
    nlohmann::json toJson() const;
};

// g0 .. g_{N+1} of the Butterworth (normalised to its 3 dB edge) or Chebyshev
// (normalised to its ripple-band edge) low-pass prototype.
std::vector<double> lowpassPrototype(ResponseShape shape, int rings, double rippleDb);

// The closed-form field couplings kappa[0..N] for the spec (before refinement).
// Throws InputError when a coupler would need kappa >= 1 (band too wide for the FSR).
std::vector<double> prototypeCouplings(const DesignSpec& spec);

// Ring length for the spec: from ringLengthUm, or from FSR = lambda0^2 / (ng L).
double specRingLengthUm(const DesignSpec& spec);

// The passband figures of a design's computed spectrum exactly as
// `ringalign spectrum --design FILE --json` measures them (2.5 FSR around
// lambda0, 20001 points, the passband nearest lambda0).
PassbandMetrics designFigures(const FilterDesign& design);

// Curvatures (eigenvalues of the Hessian of the drop in dB over the ring
// phases, dB/rad^2, ascending) with every ring on resonance. All negative:
// alignment's goal is a strict local maximum of the drop. An even-order
// Chebyshev design has a dip there by nature (a positive curvature).
std::vector<double> alignedDropCurvatures(const FilterDesign& design);

// Synthesizes and refines. Throws InputError for a malformed spec; a well-formed
// spec that cannot be met returns met == false with a reason. Butterworth and
// odd-order Chebyshev designs also keep all rings on resonance a local maximum
// of the drop (no curvature above 0), which the figures alone do not ensure.
SynthesisResult synthesizeDesign(const DesignSpec& spec, const SynthesisTolerances& tolerances = {});

}  // namespace ringalign
