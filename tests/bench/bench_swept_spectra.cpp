// Spectra at the speed of the laser, through the emulator with every link
// paced at its baud rate (board 115200, laser 9600; 10 bits a byte):
//  1. `align` with spectra before and after (1601 points over target +- 3 nm),
//     wall time from opening the ports to the result, per laser model (goal <= 5 s);
//  2. one 6001-point spectrum over 6 nm, per laser model (goal <= 4 s);
//  3. swept against stepped spectra of the same aligned die (goal: centre within
//     0.01 nm, insertion loss within 0.3 dB), dies A-D, each model.
//   bench_swept_spectra
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "alignment_run.hpp"
#include "emulator.hpp"
#include "hardware_station.hpp"

using namespace ringalign;
using namespace ringalign::devices;
using namespace std::chrono;

namespace {

EmulatorOptions emulated(const std::string& model, const std::string& die, bool paced) {
    EmulatorOptions o;
    o.chip = demoDie(die);
    o.laserModel = model;
    o.pacedLinks = paced;  // paced: the lasers' own tuning (30 ms) and sweep start (150 ms) as by default
    if (!paced) o.laser.tuneTime = o.laser.ldOnTime = milliseconds(1);  // the stepped reference, quickly
    return o;
}

std::unique_ptr<HardwareStation> open(const Emulator& e, const std::string& model, SpectrumSweep sweep) {
    HardwareStationOptions s;
    s.detector = e.chipSpec().detector;
    s.sweep = sweep;
    s.maxSpectrumPoints = 100000;
    LaserOptions l;
    l.pollInterval = milliseconds(2);  // as `ringalign align` polls
    return HardwareStation::open(e.boardPath(), e.laserPath(), model, s, {}, l);
}

double since(steady_clock::time_point t) { return duration<double>(steady_clock::now() - t).count(); }

}  // namespace

int main() {
    std::setvbuf(stdout, nullptr, _IOLBF, 0);
    std::printf("1. align, fast, die B at 1550 nm, spectra before and after of 1601 points over +- 3 nm, paced links\n");
    std::printf("%-16s %9s %9s %9s %8s %8s\n", "laser", "wall s", "align s", "spectra", "points", "aligned");
    for (const auto& model : laserModelNames()) {
        Emulator emulator(emulated(model, "B", true));
        emulator.start();
        const auto t0 = steady_clock::now();
        auto station = open(emulator, model, SpectrumSweep::Swept);
        AlignmentRunOptions o;
        o.targetNm = 1550.0;
        o.spectrumPoints = 1601;
        const AlignmentRun run = runAlignment(*station, o);
        const double wall = since(t0);
        std::printf("%-16s %9.2f %9.2f %9s %8zu %8s\n", model.c_str(), wall, run.result.seconds, "2", 
                    run.spectrumAfter.size(), run.success ? "yes" : "no");
    }

    std::printf("\n2. one 6001-point spectrum over 6 nm (1547-1553 nm, 1 pm steps), paced links\n");
    std::printf("%-16s %9s %8s\n", "laser", "seconds", "points");
    for (const auto& model : laserModelNames()) {
        Emulator emulator(emulated(model, "C", true));
        emulator.start();
        auto station = open(emulator, model, SpectrumSweep::Swept);
        const auto t0 = steady_clock::now();
        const Spectrum s = station->measureSpectrum(1547.0, 1553.0, 6001);
        std::printf("%-16s %9.2f %8zu\n", model.c_str(), since(t0), s.size());
    }

    std::printf("\n3. swept (1601 points) against stepped (the same 3.7 pm grid, unpaced), each die aligned at 1550 nm\n");
    std::printf("%-16s %-4s %14s %14s %12s %12s\n", "laser", "die", "centre swept", "centre step", "d centre", "d IL dB");
    double worstCentre = 0, worstIl = 0;
    for (const auto& model : laserModelNames()) {
        for (const char* die : {"A", "B", "C", "D"}) {
            Emulator emulator(emulated(model, die, false));
            emulator.start();
            auto station = open(emulator, model, SpectrumSweep::Swept);
            station->setWavelengthNm(1550.0);
            align(*station, AlignmentOptions{});
            const Spectrum a = station->measureSpectrum(1547.0, 1553.0, 1601);
            station->setSpectrumSweep(SpectrumSweep::Stepped);
            const Spectrum b = station->measureSpectrum(1547.0, 1553.0, 1601);
            const PassbandMetrics ma = measurePassband(a, 1550.0), mb = measurePassband(b, 1550.0);
            const double dc = ma.centerNm - mb.centerNm, dil = ma.insertionLossDb - mb.insertionLossDb;
            worstCentre = std::max(worstCentre, std::abs(dc));
            worstIl = std::max(worstIl, std::abs(dil));
            std::printf("%-16s %-4s %14.4f %14.4f %12.4f %12.3f\n", model.c_str(), die, ma.centerNm, mb.centerNm, dc,
                        dil);
        }
    }
    std::printf("worst: centre %.4f nm, insertion loss %.3f dB\n", worstCentre, worstIl);
    return 0;
}
