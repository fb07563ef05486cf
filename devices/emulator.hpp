#pragma once
// The virtual probe station: a controller board (the firmware's own protocol
// core) and a tunable laser (the laser emulations) served over two ptys, both
// looking at ONE simulated chip: the photodiode readings depend on the
// emulated laser's wavelength and power and on the heater codes. Faults can be
// injected for tests. Used by `ringalign emulate` and in-process by tests,
// which still talk to it only through the ptys.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "chip.hpp"
#include "drift.hpp"
#include "laser_emulation.hpp"
#include "line_pacer.hpp"
#include "pty.hpp"

namespace ringalign_fw {
class BoardProtocol;
}

namespace ringalign::devices {

struct EmulatorFaults {
    long closeBoardAfter = -1;   // hang up the board link after answering this many requests (-1: never)
    long garbageEvery = 0;       // garbage bytes before every K-th board reply (alternately a line of
                                 // its own and a prefix that corrupts the reply)
    long staleEvery = 0;         // every K-th board reply is preceded by a repeat of the previous one
    long delayEvery = 0;         // every K-th board reply is held back by delay
    std::chrono::milliseconds delay{0};
    long laserFaultAfter = -1;   // the laser reports an LD temperature fault after this many commands
    bool triggerCableMissing = false;  // the laser's trigger output reaches no board input
};

struct EmulatorOptions {
    ChipSpec chip;
    std::uint64_t noiseSeed = 1;
    std::string laserModel = "santec-tsl570";
    LaserEmulationOptions laser;
    std::string boardLink;  // symlink paths for the client sides; empty: none
    std::string laserLink;
    std::chrono::microseconds latency{0};  // before every reply, both devices
    // Every byte each way on each link takes 10 bits at the link's baud rate:
    // the board's at 115200 (the Due's programming port), the laser's at the
    // rate its driver opens it (laserLink(model)). Off: bytes pass at once.
    bool pacedLinks = true;
    int boardBaud = 115200;
    int laserBaud = 0;  // 0: laserLink(laserModel).serial.baud
    EmulatorFaults faults;
    // The chip's temperature (and the laser's wavelength) against the time
    // since the emulator was made, wall clock.
    DriftProfile drift;
    std::uint64_t driftSeed = 1;
};

class Emulator {
public:
    explicit Emulator(EmulatorOptions options);  // opens the ptys and the links; throws DeviceError
    ~Emulator();                                 // stops, removes the links
    Emulator(const Emulator&) = delete;
    Emulator& operator=(const Emulator&) = delete;

    void start();  // serves in two threads of its own
    void stop();

    // What a client opens: the symlink if one was asked for, else /dev/pts/N.
    std::string boardPath() const;
    std::string laserPath() const;

    long boardRequests() const { return boardRequests_.load(); }
    long laserRequests() const;
    std::vector<int> heaterCodes() const;  // as the board applies them now
    bool boardLinkClosed() const { return boardClosed_.load(); }
    double laserWavelengthNm() const;
    // The chip's temperature change now (the drift profile at the time since start), kelvin.
    double temperatureChangeK() const;
    std::optional<SweepTimeline> laserSweep() const;  // the emulated laser's current or last sweep
    const ChipSpec& chipSpec() const { return options_.chip; }
    // The board's code limit: the chip's voltage limit in DAC codes.
    int codeLimit() const;

private:
    class ChipPins;
    void serveBoard();
    void serveLaser();
    void sendBoardReply(const std::string& reply);
    // The trigger line: every edge the laser's sweep has given by now goes to
    // the board (each sampled at the wavelength of its own instant).
    void deliverTriggerEdges(ringalign_fw::BoardProtocol& protocol);

    EmulatorOptions options_;
    PtyPair boardPty_, laserPty_;
    std::unique_ptr<FdTransport> board_, laser_;
    std::unique_ptr<LaserEmulation> laserEmulation_;
    std::unique_ptr<ChipPins> pins_;
    std::atomic<bool> stop_{false};
    std::atomic<long> boardRequests_{0};
    std::atomic<bool> boardClosed_{false};
    std::string lastBoardReply_;
    LinePacer boardTx_, boardRx_, laserTx_, laserRx_;
    long edgeSweep_ = 0;  // the sweep whose edges were delivered, and how many
    int edgesDelivered_ = 0;
    std::thread boardThread_, laserThread_;
};

}  // namespace ringalign::devices
