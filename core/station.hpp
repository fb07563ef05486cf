#pragma once
// A probe station as the application sees it: the objective the alignment
// methods drive, plus the laser, spectrum sweeps and the heaters' safe state.
// Implemented by the simulated station (core/chip_station.hpp) and by the
// hardware station (devices/: controller board + tunable laser). Pure C++.
#include <string>
#include <vector>

#include "objective.hpp"
#include "spectrum.hpp"

namespace ringalign {

class SimulatedChip;
struct DetectorChain;

// Who the instruments are, as they say themselves (for the session record).
struct StationIdentity {
    std::string boardFirmware;  // board name and firmware version; "" on a simulator
    std::string laserIdn;       // the laser's *IDN? reply; "" on a simulator
};

class Station : public Objective {
public:
    // The laser: the reference wavelength the drop reading is taken at.
    virtual void setWavelengthNm(double wavelengthNm) = 0;
    virtual double wavelengthNm() const = 0;

    // Drop and through spectra at the current heater settings, in dB of the
    // input power, as a user sees them. Leaves the laser where it was.
    virtual Spectrum measureSpectrum(double startNm, double stopNm, int points) = 0;

    // Every heater to 0 V (after a fault, on close, before a chip is changed).
    virtual void safeState() = 0;

    // Heater voltage a code drives, and the configured limit no code exceeds.
    virtual double voltageForCode(double code) const = 0;
    virtual double voltageLimitV() const = 0;
    std::vector<double> voltagesV() const {
        std::vector<double> v;
        for (double c : codes()) v.push_back(voltageForCode(c));
        return v;
    }

    // One line for logs, sessions and the window title ("simulated chip C", "board /dev/ttyACM0 + TSL-570 ...").
    virtual std::string description() const = 0;

    virtual StationIdentity identity() const { return {}; }
    // The unit of Reading::drop and Reading::thru, for the session record ("V").
    virtual std::string readingUnit() const = 0;
    // The detector chain that turns readings into transmission (spectra in dB); null if none.
    virtual const DetectorChain* detectorChain() const { return nullptr; }

    // Simulators expose their chip (JSON export, true phase error); hardware returns null.
    virtual const SimulatedChip* simulatedChip() const { return nullptr; }
};

}  // namespace ringalign
