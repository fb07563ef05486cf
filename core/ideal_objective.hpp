#pragma once
// The paper's simulation as an Objective: the rings' phases are set directly,
// continuously and without noise. Setting s in [0, codeMax] of ring i puts its
// phase at startPhaseRad[i] + 2 pi s / codeMax: one period over the range.
// Readings are linear transmissions (drop, through). Allocation-free per read,
// because a 10,000-trial study makes ~1.3e8 of them.
#include <vector>

#include "filter_response.hpp"
#include "objective.hpp"

namespace ringalign {

class IdealObjective : public Objective {
public:
    // `response` is kept by reference and must outlive the objective (a study shares one).
    IdealObjective(const FilterResponse& response, std::vector<double> startPhaseRad, double codeMax = 255);

    int ringCount() const override { return response_.ringCount(); }
    double codeMax() const override { return codeMax_; }
    bool integerCodes() const override { return false; }
    // There are no heaters to protect: a setting outside [0, codeMax] wraps onto
    // the same phase one period on (the paper's simulation set phases freely).
    // A NaN setting becomes 0.
    void setCodes(const std::vector<double>& codes) override;
    std::vector<double> codes() const override { return codes_; }
    Reading read() override;
    // Same readings as setCodes + read per step, computed with the other rings' phasors held.
    std::vector<Reading> sweepRing(int ring, int first, int last, int step = 1) override;

    double phaseForSetting(int ring, double setting) const;
    // The rings' round-trip phases now (unwrapped), and their wrapped norm: the paper's ||phi||.
    std::vector<double> phasesRad() const;
    double phaseErrorRad() const { return wrappedPhaseNorm(phasesRad()); }
    // The peak: every ring on resonance.
    double alignedDropPower() const { return response_.alignedDropPower(); }

private:
    const FilterResponse& response_;
    std::vector<double> start_;
    double codeMax_;
    std::vector<double> codes_, cos_, sin_;

    void updateRing(int ring);
    Reading evaluate() const;
};

}  // namespace ringalign
