// The hold and `ringalign apply` through the emulator, over the real serial
// path: a hold while the emulated chip drifts (wall-clock time), every read
// journaled, and a session's codes put back on the board.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "emulator.hpp"
#include "hardware_station.hpp"
#include "alignment.hpp"
#include "hold_run.hpp"
#include "session.hpp"

using namespace ringalign;
using namespace ringalign::devices;
using namespace std::chrono;

namespace {

std::string tempPath(const std::string& tag) { return "/tmp/ringalign-hold-" + tag + "-" + std::to_string(::getpid()); }

EmulatorOptions driftingDie(const std::string& drift) {
    EmulatorOptions o;
    o.chip = demoDie("C");
    o.laser.tuneTime = milliseconds(2);
    o.laser.ldOnTime = milliseconds(5);
    o.drift = parseDriftProfile(drift);
    o.pacedLinks = false;  // the hold's logic over the serial path; what paced links give is the benches' to say
    return o;
}

std::unique_ptr<HardwareStation> openStation(const Emulator& emulator) {
    HardwareStationOptions s;
    s.detector = emulator.chipSpec().detector;
    LaserOptions laserOptions;
    laserOptions.pollInterval = milliseconds(2);
    return HardwareStation::open(emulator.boardPath(), emulator.laserPath(), "santec-tsl570", s, {}, laserOptions);
}

std::string run(const std::string& command, int& exitCode) {
    std::FILE* pipe = ::popen(command.c_str(), "r");
    std::string out;
    char buffer[4096];
    size_t n;
    while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) out.append(buffer, n);
    const int status = ::pclose(pipe);
    exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return out;
}

}  // namespace

TEST(HoldDevices, HoldsThroughTheEmulatorWhileItDriftsAndJournalsEveryRead) {
    Emulator emulator(driftingDie("ramp:0.5"));
    emulator.start();
    const std::string session = tempPath("session.json");
    std::remove(session.c_str());
    long reads = 0;
    HoldRun run;
    {
        auto station = openStation(emulator);
        HoldRunOptions o;
        o.targetNm = 1550.6;
        o.seconds = 3;
        o.sessionPath = session;
        o.progress = [&](const std::string&, const std::vector<double>&, const Reading&, double) { ++reads; };
        run = runHold(*station, o);
    }
    EXPECT_TRUE(run.held());
    EXPECT_NEAR(run.hold.seconds, 3.0, 0.3);
    EXPECT_LE(run.hold.lockReads / run.hold.seconds, 1010.0);
    EXPECT_GT(emulator.temperatureChangeK(), 1.5) << "the emulated chip warmed during the hold";
    // judged by the physics at the emulator's temperature now
    ChipSpec spec = emulator.chipSpec();
    SimulatedChip truth(spec);
    truth.setTemperatureChangeK(emulator.temperatureChangeK());
    std::vector<double> codes;
    for (int c : emulator.heaterCodes()) codes.push_back(c);
    EXPECT_LT(truth.dropShortfallDb(1550.6, codes), 1.0);
    EXPECT_EQ(codes, run.hold.codes) << "the board holds the codes the hold ended on";
    const Session s = loadSession(session);
    EXPECT_TRUE(s.complete);
    EXPECT_EQ(static_cast<long>(s.reads.size()), reads) << "every read journaled";
    EXPECT_GT(run.hold.lockReads, 300) << "the lock read on through the paced serial links";
    std::remove(session.c_str());
}

TEST(HoldDevices, ApplyPutsASessionsCodesBackWithinTheLimit) {
    EmulatorOptions o = driftingDie("none");
    o.boardLink = tempPath("board");
    o.laserLink = tempPath("laser");
    o.chip.voltageLimitV = 2.5;  // the board's own limit: code 212
    Emulator emulator(o);
    emulator.start();
    Session s;
    s.createdUtc = utcTimestampNow();
    s.station = "test";
    s.method = "hold";
    s.targetNm = 1550;
    s.result = {{"codes", {10, 200, 230, 0, 77}}};
    s.complete = true;
    const std::string path = tempPath("apply.json");
    saveSession(s, path);
    int exitCode = -1;
    const std::string out = run(std::string(RINGALIGN_BINARY) + " apply --json --board " + o.boardLink +
                                    " --session " + path + " --voltage-limit 2.4 2>/dev/null",
                                exitCode);
    ASSERT_EQ(exitCode, 0) << out;
    const nlohmann::json j = nlohmann::json::parse(out);
    const int limit = static_cast<int>(std::floor(2.4 / 3.0 * 255 + 1e-9));
    EXPECT_EQ(j["code_limit"].get<int>(), limit);
    EXPECT_EQ(emulator.heaterCodes(), (std::vector<int>{10, 200, limit, 0, 77}))
        << "the board holds the codes after the link closed";
    EXPECT_EQ(j["clamped_rings"], nlohmann::json::array({2}));
    // a session whose codes do not fit is refused with the reason
    s.result = {{"codes", {1, 2, 3, 4, 5, 6, 7}}};
    saveSession(s, path);
    run(std::string(RINGALIGN_BINARY) + " apply --board " + o.boardLink + " --session " + path + " 2>/dev/null",
        exitCode);
    EXPECT_EQ(exitCode, 2);
    std::remove(path.c_str());
}

TEST(HoldDevices, ReconnectingKeepsTheAlignedCodesWithinTheLimit) {
    Emulator emulator(driftingDie("none"));
    emulator.start();
    std::vector<double> aligned;
    {
        auto station = openStation(emulator);
        station->setWavelengthNm(1550.6);
        const AlignmentResult result = align(*station, AlignmentOptions{});
        ASSERT_FALSE(result.aborted);
        aligned = station->codes();
        ASSERT_LT(SimulatedChip(emulator.chipSpec()).dropShortfallDb(1550.6, aligned), 1.0) << "aligned";
    }  // a clean disconnect: the board holds the codes, watchdog off
    const std::vector<int> board = emulator.heaterCodes();
    const std::vector<int> held(board.begin(), board.begin() + 5);
    ASSERT_EQ(std::vector<double>(held.begin(), held.end()), aligned);
    {
        auto station = openStation(emulator);
        EXPECT_EQ(station->codes(), aligned) << "connecting reads the board's codes and keeps them";
        EXPECT_TRUE(station->connectNote().empty());
        station->read();
        const std::vector<int> after = emulator.heaterCodes();
        EXPECT_EQ(std::vector<int>(after.begin(), after.begin() + 5), held);
    }
    // reconnecting with a lower limit clamps what is above it, and says so
    const int top = *std::max_element(held.begin(), held.end());
    ASSERT_GT(top, 1);
    HardwareStationOptions s;
    s.detector = emulator.chipSpec().detector;
    s.voltageLimitV = (top - 1) * 3.0 / 255;
    auto station = HardwareStation::open(emulator.boardPath(), emulator.laserPath(), "santec-tsl570", s);
    EXPECT_EQ(station->limitCode(), top - 1);
    EXPECT_NE(station->connectNote().find("clamped"), std::string::npos) << station->connectNote();
    const std::vector<int> clamped = emulator.heaterCodes();
    for (int i = 0; i < 5; ++i) {
        EXPECT_EQ(station->codes()[i], std::min(held[i], top - 1));
        EXPECT_EQ(clamped[i], std::min(held[i], top - 1)) << "the board never stays above the limit";
    }
}
