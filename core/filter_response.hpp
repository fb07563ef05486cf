#pragma once
#include <complex>
#include <vector>

#include <Eigen/Dense>

#include "filter_design.hpp"

namespace ringalign {

struct FilterFields {
    std::complex<double> drop;
    std::complex<double> thru;
};

// Drop and through responses of a series-coupled ring filter for given
// round-trip phases (the paper's Eq. 1), O(N) per evaluation.
//
// The backward recursion over couplers, rho_k = (t_k - g_k)/(1 - t_k g_k) with
// g_k = a_{k+1} z_{k+1} rho_{k+1}, is carried as a fraction rho_k = n_k/d_k so
// that no complex division is needed: n' = t d - a z n, d' = d - t a z n. The
// product of the denominators (1 - t_k g_k) telescopes to d_0, so
// |T_D|^2 = prod(kappa^2) prod(a) / |d_0|^2. d_0 is multilinear in the z_i,
// which is why 1/|T_D|^2 along one ring's phase is A + B cos(phi) + C sin(phi).
class FilterResponse {
public:
    explicit FilterResponse(const FilterDesign& design);
    // Per-ring round-trip field transmission instead of the design's uniform loss.
    FilterResponse(const FilterDesign& design, const std::vector<double>& ringAmplitude);

    int ringCount() const { return ringCount_; }
    const FilterDesign& design() const { return design_; }
    const std::vector<double>& ringAmplitude() const { return amplitude_; }

    // phasesRad: ringCount() round-trip phases; 0 (mod 2 pi) is on resonance.
    FilterFields fields(const double* phasesRad) const;
    double dropPower(const double* phasesRad) const;
    double dropPower(const std::vector<double>& phasesRad) const { return dropPower(phasesRad.data()); }
    double thruPower(const double* phasesRad) const;

    // |T_D|^2 with every ring on resonance: the aligned filter's peak.
    double alignedDropPower() const;
    // The detuning of ring `ring` (the others on resonance) at which the drop
    // falls to half its aligned peak; pi when it never does.
    double alignedHalfWidthRad(int ring) const;
    // The same along the common mode (every ring detuned alike, as a change of
    // wavelength does): the passband's half-width at half drop, in phase.
    double alignedCommonHalfWidthRad() const;
    // d^2 |T_D|^2 / (d phi_i d phi_j) with every ring on resonance (central
    // differences): the aligned peak's curvature, negative on the diagonal at a maximum.
    double alignedDropCurvature(int i, int j) const;
    // The through port's feature along ring `ring` as the through pass meets
    // it: the rings before on resonance, those after half a period off. Its
    // half-width at half depth (pi when it has none).
    double passFeatureHalfWidthRad(int ring) const;

    // The same from unit phasors z_i = exp(-j phi_i), given as cos and sin parts.
    // Returns d_0 and n_0 (through = n_0/d_0).
    void denominator(const double* cosPhi, const double* sinPhi, std::complex<double>& d0,
                     std::complex<double>& n0) const;
    // prod(kappa^2) * prod(a): the numerator of |T_D|^2.
    double dropNumerator() const { return dropNumerator_; }

private:
    // The detuning t in [0, pi] at which the drop at phases t * direction falls to
    // half its aligned peak (bisected: pi when it never does).
    double halfDropDetuningRad(const std::vector<double>& direction) const;

    FilterDesign design_;
    int ringCount_;
    std::vector<double> t_;          // through coupling sqrt(1 - kappa^2), per coupler
    std::vector<double> amplitude_;  // per ring
    double dropNumerator_;
    double dropFieldScale_;          // prod(kappa) * sqrt(prod(a))
};

inline void FilterResponse::denominator(const double* cosPhi, const double* sinPhi, std::complex<double>& d0,
                                 std::complex<double>& n0) const {
    // rho_N = t_N = n/d with d = 1
    double nRe = t_[ringCount_], nIm = 0.0, dRe = 1.0, dIm = 0.0;
    for (int k = ringCount_ - 1; k >= 0; --k) {
        // ring k (0-based) sits between couplers k and k+1; z = exp(-j phi) = cos - j sin
        const double a = amplitude_[k];
        const double zRe = a * cosPhi[k], zIm = -a * sinPhi[k];
        const double wRe = zRe * nRe - zIm * nIm;
        const double wIm = zRe * nIm + zIm * nRe;
        const double t = t_[k];
        const double newNRe = t * dRe - wRe, newNIm = t * dIm - wIm;
        dRe -= t * wRe;
        dIm -= t * wIm;
        nRe = newNRe;
        nIm = newNIm;
    }
    d0 = {dRe, dIm};
    n0 = {nRe, nIm};
}

// Wrap to (-pi, pi].
double wrapPhase(double phaseRad);
// Euclidean norm of the wrapped phases: the paper's ||phi||.
double wrappedPhaseNorm(const std::vector<double>& phasesRad);

// The curvature of the log drop at alignment, H(i, j) per rad^2: the aligned
// drop's second derivatives over its value.
Eigen::MatrixXd alignedLogDropCurvature(const FilterResponse& response);

// H normalised by its diagonal, D^-1/2 H D^-1/2 with D = |diag H|: how the
// rings pull on each other (diagonal -1 at a peak), apart from each ring's
// own width, which a chip's heaters and couplers set.
Eigen::MatrixXd normalisedByDiagonal(const Eigen::MatrixXd& logCurvature);

}  // namespace ringalign
