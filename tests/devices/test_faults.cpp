// Faults on the real serial path: the board unplugged mid-alignment, garbage,
// replies to the wrong request, delayed and missing replies, laser errors.
// The emulator injects them; the client only sees its ptys.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <thread>

#include "alignment_run.hpp"
#include "emulator.hpp"
#include "hardware_station.hpp"
#include "session.hpp"

using namespace ringalign;
using namespace ringalign::devices;
using namespace std::chrono;

namespace {

EmulatorOptions faultyOptions(const EmulatorFaults& faults, const std::string& model = "santec-tsl570") {
    EmulatorOptions o;
    o.chip = demoDie("A");
    o.laserModel = model;
    o.laser.tuneTime = milliseconds(1);
    o.laser.ldOnTime = milliseconds(2);
    o.faults = faults;
    return o;
}

std::unique_ptr<HardwareStation> connect(const Emulator& emulator, milliseconds replyTimeout = milliseconds(200)) {
    HardwareStationOptions s;
    s.detector = emulator.chipSpec().detector;
    BoardOptions b;
    b.replyTimeout = replyTimeout;
    LaserOptions l;
    l.pollInterval = milliseconds(1);
    return HardwareStation::open(emulator.boardPath(), emulator.laserPath(), "santec-tsl570", s, b, l);
}

AlignmentRunOptions quickRun(const std::string& sessionPath = "") {
    AlignmentRunOptions o;
    o.targetNm = 1550.0;
    o.spectrumPoints = 61;
    o.sessionPath = sessionPath;
    return o;
}

std::string tempPath(const std::string& tag) {
    return "/tmp/ringalign-faults-" + tag + "-" + std::to_string(::getpid());
}

double dropBelowAlignedDb(const Emulator& emulator, const std::vector<double>& codes) {
    SimulatedChip truth(emulator.chipSpec());
    return 10 * std::log10(truth.alignedDropTransmission() / std::norm(truth.fields(1550.0, codes).drop));
}

}  // namespace

TEST(Faults, BoardUnpluggedMidAlignmentStopsTheRunWithinTwoSecondsAndKeepsEveryRead) {
    EmulatorFaults f;
    f.closeBoardAfter = 3 + 61 + 60;  // connect, the spectrum before, then 60 requests into the alignment
    Emulator emulator(faultyOptions(f));
    emulator.start();
    auto station = connect(emulator);
    const std::string session = tempPath("unplugged.json");
    std::atomic<bool> done{false};
    steady_clock::time_point closedAt{};
    std::thread watcher([&] {
        while (!done && !emulator.boardLinkClosed()) std::this_thread::sleep_for(microseconds(200));
        closedAt = steady_clock::now();
    });
    try {
        runAlignment(*station, quickRun(session));
        done = true;
        watcher.join();
        FAIL() << "the run must stop with a device error";
    } catch (const DeviceError& e) {
        const auto failedAt = steady_clock::now();
        done = true;
        watcher.join();
        EXPECT_NE(std::string(e.what()).find("closed"), std::string::npos) << e.what();
        EXPECT_LT(duration_cast<milliseconds>(failedAt - closedAt).count(), 2000);
    }
    ASSERT_TRUE(emulator.boardLinkClosed());
    const Session saved = loadSession(session);
    EXPECT_EQ(static_cast<long>(saved.reads.size()), station->readCount()) << "every read up to the fault";
    EXPECT_GT(saved.reads.size(), 10u);
    EXPECT_TRUE(saved.result.contains("error"));
    std::remove(session.c_str());
    std::remove(journalPathFor(session).c_str());
}

TEST(Faults, SilentBoardGivesAClearErrorAfterBoundedRetriesNotAHang) {
    EmulatorFaults f;
    f.delayEvery = 1;
    f.delay = milliseconds(400);  // every reply later than the client waits
    Emulator emulator(faultyOptions(f));
    emulator.start();
    BoardOptions impatient;
    impatient.replyTimeout = milliseconds(100);
    impatient.attempts = 3;
    const auto start = steady_clock::now();
    try {
        BoardClient client(openTransport(emulator.boardPath(), SerialSettings{}), impatient);
        FAIL() << "expected an error";
    } catch (const DeviceError& err) {
        const auto took = duration_cast<milliseconds>(steady_clock::now() - start).count();
        EXPECT_NE(std::string(err.what()).find("after 3 attempts"), std::string::npos) << err.what();
        EXPECT_NE(std::string(err.what()).find("ID"), std::string::npos) << "names the request: " << err.what();
        EXPECT_LT(took, 1500);
    }
}

TEST(Faults, DeviceErrorMidRunWithTheBoardStillConnectedLeavesHeatersAtZero) {
    EmulatorFaults f;
    f.delayEvery = 3 + 61 + 80;  // one reply, 80 requests into the alignment, comes far too late
    f.delay = milliseconds(600);
    Emulator emulator(faultyOptions(f));
    emulator.start();
    HardwareStationOptions s;
    s.detector = emulator.chipSpec().detector;
    BoardOptions b;
    b.replyTimeout = milliseconds(100);
    b.attempts = 1;  // no retry: the first timeout is the fault
    auto station = HardwareStation::open(emulator.boardPath(), emulator.laserPath(), "santec-tsl570", s, b);
    EXPECT_THROW(runAlignment(*station, quickRun()), DeviceError);
    EXPECT_FALSE(emulator.boardLinkClosed());
    // the board is still busy with the late reply when SAFE goes out; it acts on it right after
    for (int i = 0; i < 150 && emulator.heaterCodes() != std::vector<int>(5, 0); ++i)
        std::this_thread::sleep_for(milliseconds(10));
    EXPECT_EQ(emulator.heaterCodes(), std::vector<int>(5, 0)) << "the run commanded the heaters safe";
}

TEST(Faults, GarbageBeforeRepliesIsRetriedAndTheAlignmentStillSucceeds) {
    EmulatorFaults f;
    f.garbageEvery = 9;  // alternately a garbage line and a corrupted reply
    Emulator emulator(faultyOptions(f));
    emulator.start();
    auto station = connect(emulator, milliseconds(150));
    const AlignmentRun run = runAlignment(*station, quickRun());
    EXPECT_LT(dropBelowAlignedDb(emulator, run.result.codes), 1.0);
    EXPECT_GT(station->board().roundTrips(), emulator.boardRequests() - 1) << "retries happened";
}

TEST(Faults, RepliesToTheWrongRequestAreNeverTakenForTheRightOne) {
    EmulatorFaults f;
    f.staleEvery = 5;  // a repeat of the previous reply before every 5th
    Emulator emulator(faultyOptions(f));
    emulator.start();
    auto station = connect(emulator);
    // a read after a stale SETALL "OK" must still be a reading, and at the new codes
    SimulatedChip truth(emulator.chipSpec());
    for (int k = 0; k < 12; ++k) {
        const std::vector<double> codes{double(20 * k), 10, 200, 30, double(255 - 20 * k)};
        station->setCodes(codes);
        const Reading r = station->read();
        const double ideal = truth.idealReading(1550.0, codes).thru;
        EXPECT_NEAR(r.thru, ideal, 0.02 * ideal + 0.01) << "step " << k;
    }
    const AlignmentRun run = runAlignment(*station, quickRun());
    EXPECT_LT(dropBelowAlignedDb(emulator, run.result.codes), 1.0);
}

TEST(Faults, DelayedRepliesBeyondTheTimeoutAreRetried) {
    EmulatorFaults f;
    f.delayEvery = 25;
    f.delay = milliseconds(120);  // > the client's 80 ms: the late reply arrives under an old tag
    Emulator emulator(faultyOptions(f));
    emulator.start();
    auto station = connect(emulator, milliseconds(80));
    for (int k = 0; k < 60; ++k) {
        station->setCodes({double(k), double(2 * k), 0, 0, double(k)});
        station->read();
    }
    station->applyPending();
    EXPECT_EQ(emulator.heaterCodes(), (std::vector<int>{59, 118, 0, 0, 59}));
    EXPECT_GT(station->board().roundTrips(), 61);
}

TEST(Faults, LaserErrorIsReportedAsADeviceErrorNamingIt) {
    EmulatorFaults f;
    f.laserFaultAfter = 40;
    Emulator emulator(faultyOptions(f));
    emulator.start();
    auto station = connect(emulator);
    try {
        for (int i = 0; i < 100; ++i) station->setWavelengthNm(1550.0 + 0.01 * (i % 5));
        FAIL() << "the laser's fault must surface";
    } catch (const DeviceError& e) {
        const std::string what = e.what();
        EXPECT_TRUE(what.find("emperature") != std::string::npos || what.find("LD") != std::string::npos) << what;
    }
}

TEST(Faults, AlignCommandExitsThreeWhenTheBoardIsUnplugged) {
    const std::string board = tempPath("board"), laser = tempPath("laser"), session = tempPath("cli.json");
    const pid_t emulator = ::fork();
    ASSERT_GE(emulator, 0);
    if (emulator == 0) {
        std::freopen("/dev/null", "w", stdout);
        ::execl(RINGALIGN_BINARY, RINGALIGN_BINARY, "emulate", "--board", board.c_str(), "--laser", laser.c_str(),
                "--chip", "A", "--laser-tune-ms", "1", "--close-board-after", "250", static_cast<char*>(nullptr));
        ::_exit(127);
    }
    for (int i = 0; i < 200 && ::access(laser.c_str(), F_OK) != 0; ++i) std::this_thread::sleep_for(milliseconds(10));
    const std::string command = std::string(RINGALIGN_BINARY) + " align --target 1550 --board " + board + " --laser " +
                                laser + " --laser-model santec-tsl570 --session " + session + " 2>" + session + ".err";
    const auto start = steady_clock::now();
    const int status = std::system(command.c_str());
    const auto took = duration_cast<milliseconds>(steady_clock::now() - start).count();
    ::kill(emulator, SIGTERM);
    int emulatorStatus = 0;
    ::waitpid(emulator, &emulatorStatus, 0);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 3);
    std::ifstream err(session + ".err");
    const std::string message((std::istreambuf_iterator<char>(err)), std::istreambuf_iterator<char>());
    EXPECT_NE(message.find("device error"), std::string::npos) << message;
    EXPECT_LT(took, 20000);
    const Session saved = loadSession(session);
    EXPECT_GT(saved.reads.size(), 100u);
    EXPECT_TRUE(WIFEXITED(emulatorStatus) && WEXITSTATUS(emulatorStatus) == 0) << "emulate stops cleanly on SIGTERM";
    EXPECT_NE(::access(board.c_str(), F_OK), 0) << "links removed";
    EXPECT_NE(::access(laser.c_str(), F_OK), 0);
    for (const std::string& p : {session, session + ".err", journalPathFor(session)}) std::remove(p.c_str());
}
