#pragma once
// The hold (lock): after an alignment, keep the drop at its maximum while the
// chip's temperature wanders, with small measured corrections. Like the
// alignment methods it sees only an Objective (heater settings, one reading,
// an abort check) plus a clock, so it runs the same on the simulator, through
// the emulator and on hardware. docs/hold.md explains the method.
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "objective.hpp"

namespace ringalign {

// Time as the hold sees it: wall-clock on hardware, simulated on a simulator
// (where waiting lets the simulated time, and the drift, move on).
class HoldClock {
public:
    virtual ~HoldClock() = default;
    virtual double nowS() = 0;
    virtual void waitUntilS(double tS) = 0;
};

// std::chrono::steady_clock, sleeping to wait.
class SteadyHoldClock : public HoldClock {
public:
    SteadyHoldClock();
    double nowS() override;
    void waitUntilS(double tS) override;

private:
    double originS_;
};

struct HoldOptions {
    // The read budget: on average since the lock began, at most this many
    // reads per second. Within it the reads are spaced so the rings move about
    // half a dither per cycle (slow drift, fewer reads, less probing), at
    // most slowestReadIntervalS apart so a sudden step is seen soon.
    double maxReadsPerSecond = 1000;
    double slowestReadIntervalS = 0.005;
    // Highest heater code the station's voltage limit allows (<= codeMax);
    // negative: codeMax.
    double codeLimit = -1;
    // Heaters: phase = slope * (code / codeMax)^2. Known slopes (rad at full
    // scale, one per ring, from an earlier calibration); empty: the hold
    // measures them first, one sweep per ring, fitted within the range below.
    std::vector<double> fullScalePhaseRad;
    double minFullScalePhaseRad = 1.0 * 6.283185307179586;
    double maxFullScalePhaseRad = 3.0 * 6.283185307179586;
    // Codes per step of the calibration sweep; a local maximum of its drop a
    // period from the aligned peak, at least this fraction of it, measures
    // the heater's period.
    int calibrationStepCodes = 4;
    double aliasPeakFraction = 0.1;
    // Readings of the aligned state that measure the reference drop and the noise.
    int referenceReads = 8;
    // The drop change a ring's dither aims at, in detector-noise standard
    // deviations of one reading; the common-mode edge probes aim at
    // edgeNoiseMultiple of them. Both are kept below maxProbeLossFraction.
    double ditherNoiseMultiple = 12;
    double edgeNoiseMultiple = 40;
    double maxProbeLossFraction = 0.02;
    // A ring heading for an end of its range relocks once within this phase of
    // it (when its alias lands clear of the other end): room for the
    // neighbours, whose heaters a relock moves by their crosstalk (a few
    // per cent of a period each).
    double endMarginRad = 0.4;
    // A neighbour's move after a relock, as a fraction of the jump, is taken
    // as their crosstalk (and applied ahead of the next jump) when below this.
    double maxCrosstalk = 0.2;
    // The design's log-drop curvature over the rings' phases at alignment
    // (N x N, from the filter's design; empty: unknown). With it the lock
    // point is the code-grid point the cycle's ring fits jointly put highest,
    // not each ring's nearest code (docs/hold.md, "The joint lock point").
    // Used only when it curves down along every direction by at least
    // jointSoftestCurvature of a ring's own curvature (couplingIsTrusted,
    // hold_joint.hpp): a few per cent, what heater crosstalk changes.
    Eigen::MatrixXd designLogCurvature;
    double jointSoftestCurvature = 0.03;
    int jointSteps = 3;  // code steps of that search per cycle, at most
    // Lost: the drop below lostFraction of the reference for lostAfterReadsPerRing
    // x N reads in a row. The hold then re-aligns once (fast) and carries on;
    // lost again at once, it ends.
    double lostFraction = 0.5;
    int lostAfterReadsPerRing = 100;

    // Called between reads: false ends the hold (time is up, SIGINT).
    std::function<bool()> keepGoing;
    // Called once the lock begins (after the reference and the calibration).
    std::function<void()> lockStarted;
    // Called after each relock with the ring.
    std::function<void(int ring)> relocked;
};

struct RelockEvent {
    int ring = 0;
    double timeS = 0;     // since the hold began, by the hold's clock
    bool upward = true;   // to the alias one period higher in heater power
    long reads = 0;       // reads the relock took before the lock went on
};

struct HoldResult {
    std::vector<double> codes;             // applied at the end
    std::vector<double> fullScalePhaseRad;  // the heater calibration used
    double referenceDrop = 0;              // the aligned drop reading the lock keeps (raised when the lock reads higher)
    double noiseFraction = 0;              // one reading's noise over the reference
    long reads = 0;                        // all reads of the hold, calibration included
    long calibrationReads = 0;
    long lockReads = 0;                    // reads while locked
    long cycles = 0;                       // lock cycles (each fits every ring once)
    long commonBalances = 0;               // cycles that balanced the passband's edges
    double seconds = 0;                    // locked, by the clock
    std::vector<RelockEvent> relocks;
    int realignments = 0;
    bool lost = false;                     // the filter was lost and could not be found again
    bool aborted = false;
    // The lowest lock-point reading (not the probes) below the reference, dB.
    double worstReadingShortfallDb = 0;
};

// Holds the filter at its current settings (which should be aligned) until
// keepGoing() says stop, the filter is lost for good, or an abort. Throws
// DeviceError on a fault and InputError on bad options.
HoldResult holdAlignment(Objective& objective, HoldClock& clock, const HoldOptions& options);

}  // namespace ringalign
