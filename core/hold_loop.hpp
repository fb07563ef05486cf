#pragma once
// The hold's state and steps (hold.cpp: measurements and fits; hold_loop.cpp:
// the loop and the relocks). Internal to core; exposed for unit tests.
#include <vector>

#include "hold.hpp"
#include "hold_joint.hpp"

namespace ringalign::hold_detail {

// The phase offset at which the drop along one ring has lost `loss` (relative)
// of its peak, for a ring whose drop halves at halfWidthRad.
double phaseForLoss(double loss, double halfWidthRad);

// The log drop's curvature along one ring at its peak, per rad^2, for a ring
// whose drop halves at halfWidthRad: along one ring 1/drop = A - R cos(delta),
// so d2 ln(drop) = -R / (A - R) = -1 / (1 - cos hw). Returned positive.
double ringLogCurvature(double halfWidthRad);

// One reading's noise (standard deviation) from readings of one setting
// taken in turn, about the straight line through them (three or more):
// a drift while they were read is not noise.
double readingNoise(const std::vector<double>& readings);

class HoldLoop {
public:
    HoldLoop(Objective& objective, HoldClock& clock, const HoldOptions& options);
    HoldResult run();

    // Heater drive (code / codeMax)^2, in which a ring's phase is linear.
    double driveOf(double code) const;
    double codeFor(double drive) const;  // rounded, within [0, codeLimit]
    std::vector<double> codesFor(const std::vector<double>& drives) const;
    // The codes of the lock point as the loop holds it now.
    std::vector<double> lockCodes() const { return codesFor(drive_); }

private:
    Objective& objective_;
    HoldClock& clock_;
    const HoldOptions& options_;
    const int n_;
    double codeMax_ = 0, codeLimit_ = 0, driveLimit_ = 0;
    std::vector<double> drive_;         // where each ring is held (may sit just beyond an end)
    std::vector<double> slope_;         // rad of phase per unit drive
    std::vector<bool> periodKnown_;     // measured (an alias peak seen), not just fitted
    std::vector<std::vector<double>> crosstalk_;  // [j][i]: ring j's phase per ring i's, learnt at relocks
    std::vector<double> halfWidthRad_;  // each ring's loaded half-width at half drop, measured
    double commonWidthRad_ = 0;         // the edge probes' common-mode offset
    double commonGainRad_ = 0;          // rad of centre offset per unit of edge balance
    double commonLossAtWidth_ = 0;      // the passband top's loss at the edge probes' offset, measured
    double commonShapePower_ = 2;       // ... growing as offset^p
    double lastBalanceS_ = -1;          // when the common mode was last balanced
    double commonVelocityRadPerS_ = 0;  // how fast the balances found it drifting, signed, smoothed
    bool lockReadLow_ = false;          // a lock-point reading as low as an edge probe since the last balance
    double bestLockSinceBalance_ = 0;   // the highest lock-point reading since then
    double lockReadingAverage_ = 0;     // the lock point's readings, smoothed over about ten
    HoldResult result_;
    bool paced_ = false, locked_ = false;
    double lastReadS_ = -1e300;
    long lowRun_ = 0, lowRunLimit_ = 0;
    double lockStartS_ = 0;
    double readIntervalS_ = 0;          // between paced reads: what the drift needs (>= the budget's)
    std::vector<double> driftRate_;     // each ring's drift, drive per second, smoothed over the cycles
    std::vector<bool> jumped_;          // relocked this cycle: its moves are no drift
    Eigen::MatrixXd coupling_;          // the design's normalised curvature (empty: unknown)
    std::vector<FitRecord> fits_;   // each ring's last fit, this cycle
    std::vector<bool> fitted_;          // ... and whether it holds one since the cycle began

    // One paced read at these codes; counts it and watches for a lost filter.
    double readCodes(const std::vector<double>& codes);
    // The heaters to the lock point's codes (no read) when they are elsewhere.
    void parkOnLockPoint();
    void measureReference();
    void calibrate();
    void calibrateRing(int ring, const std::vector<double>& drive, const std::vector<double>& drop);
    // Relock of a ring whose period is not measured yet: a sweep over where the alias can be.
    bool findAlias(int ring, double fromDrive, bool upward);
    double ditherLoss() const;
    double edgeLoss() const;
    double ringProbeRad(int ring) const;
    double codeStepRad(int ring) const;  // the phase of one code at the ring's lock point
    // Ring `ring` alone: three readings about probeRad apart, the exact
    // 1/drop sinusoid through them, the ring to its peak (at most maxMoveRad).
    // Returns the phase moved.
    double fitRing(int ring, double probeRad, double maxMoveRad);
    // A run of neighbouring rings (first..last) moved together by a code each.
    struct FitRun {
        int first = -1, last = -1;
    };
    // The rings of `run` together by a code each way: the parabola of the
    // log drop through the three readings, all to its peak (at most a code
    // and a half), recorded as `owner`'s fit. False (nothing moved) when the
    // readings curve up or a code would leave the range.
    bool fitRun(int owner, const FitRun& run);
    // The run of neighbours holding this ring whose codes moved together
    // cost the drop least, when that is less than half what this ring's code
    // alone costs (the design's coupling and the rings' widths); none: first -1.
    FitRun cheaperRun(int ring, double* costRatio = nullptr) const;
    // This cycle's run for each ring fitted with its neighbours (first -1:
    // fitted alone): the greatest savings first, and the other rings of a
    // run fitted alone in their own turn, so that the cycle's fits stay independent.
    std::vector<FitRun> runPlan() const;
    std::vector<double> shiftedCommon(double phaseRad) const;
    double edgeBalance(double offsetRad);
    void measureCommonWidth();
    double commonLoss(double offsetRad);
    // All rings by one phase towards the passband's centre; returns the move.
    double centreCommon();
    void lockCycle();
    // After a cycle that began at startS with the rings at `before`: each
    // ring's drift rate, and the read interval that follows it.
    void paceReads(const std::vector<double>& before, double startS, long readsAtStart);
    // The edge balance costs two reads an edge probe's loss below the top,
    // and the ring fits cannot see the common mode (a flat passband's
    // valley). With the design's coupling trusted, balance when the lock
    // point reads as low as an edge probe below its best since the last
    // balance (a step, or the centre drifted off), or when the common drift
    // the balances measured could have moved the centre far enough to cost a
    // dither; without it, every cycle.
    bool commonBalanceDue() const;
    void balanceCommonMode();
    void polishPairs();
    // The cycle's fits jointly (hold_joint.hpp): the lock point to the grid point they put highest.
    void jointLockPoint();
    // A ring whose drive left its range: to the alias one period away.
    void keepInRange(int ring);
    void relock(int ring, bool upward);
    bool moveToAlias(int ring, bool upward);
    void recentre();
    bool lostForGood();
    void noteLockReading(double drop);
};

}  // namespace ringalign::hold_detail
