#pragma once
// The fit behind measureCalibration (core/calibration_measure.cpp): the
// design's response, with each coupler, the loss and the detector gains free,
// fitted to readings taken at known heater drives. Ring i's phase is
//   delta_i + sum_j X_ij s_j (drive_j - startDrive_j),
// X the crosstalk matrix (diagonal 1), s_j heater j's full-scale phase.
#include <vector>

#include <Eigen/Core>

#include "filter_design.hpp"
#include "objective.hpp"

namespace ringalign::calibration_detail {

struct Observation {
    std::vector<double> drive;  // (code / codeMax)^2 per ring
    Reading reading;
    int sweptRing = -1;         // the ring a sweep moved (-1: none)
    bool coarse = false;        // that sweep ran over the whole range
};

// One reading's noise at each port (1 sigma), from repeated readings.
struct ReadingNoise {
    double drop = 0, thru = 0;
};
ReadingNoise readingNoise(const std::vector<Reading>& repeats);

struct FitInput {
    FilterDesign design;
    std::vector<double> startDrive;
    std::vector<Observation> observations;
    ReadingNoise noise;
    double minSlopeRad = 0, maxSlopeRad = 0;
    std::vector<double> slopeGuessRad;  // empty: from each coarse sweep
};

struct FitOutput {
    std::vector<double> slopeRad, slopeRelativeSigma;
    Eigen::MatrixXd crosstalk, crosstalkSigma;
    double reducedChiSquare = 0;
    bool converged = false;
};

FitOutput fitCalibration(const FitInput& input);

}  // namespace ringalign::calibration_detail
