#pragma once
// The host side of the controller board protocol (devices/firmware/PROTOCOL.md).
// Every request is tagged; replies with another tag, garbage, partial lines
// and silence are retried a bounded number of times, then DeviceError naming
// the board, the request and the last thing received. A closed link is never
// retried. Every request is idempotent (absolute settings), so a retry is safe.
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "objective.hpp"  // Reading, DeviceError
#include "transport.hpp"

namespace ringalign::devices {

struct BoardInfo {
    std::string name;
    std::string firmwareVersion;
    int channels = 0;
    int dacBits = 0;
    double dacFullScaleV = 0;
    int adcBits = 0;
    double adcRefV = 0;
    int codeLimit = 0;   // highest code the board accepts (its configured heater limit)
    int settleUs = 0;
    int watchdogMs = 0;
    int maxRequestBytes = 0;
    int captureMaxPoints = 0;  // triggered capture (ARM/FETCH): 0 on firmware without it
};

// One FETCH of a triggered capture: where it stands and the readings from `first` on.
struct CaptureChunk {
    std::string state;  // idle | armed | done | timeout | stopped
    int captured = 0;   // edges taken so far
    int first = 0;
    std::vector<Reading> readings;  // ADC volts (mean of the samples per edge, whole counts)
};

// One reply line, parsed. Strict: anything else than `[#N ]OK[ words]` or
// `[#N ]ERR <code> <text>` in printable ASCII is rejected.
struct BoardReply {
    bool tagged = false;
    std::uint32_t tag = 0;
    bool ok = false;
    int errorCode = 0;
    std::string errorText;
    std::vector<std::string> words;  // after OK
};
// False (and `why`) for a line that is not a well-formed reply.
bool parseBoardReply(const std::string& line, BoardReply& reply, std::string& why);
// The payloads; throw DeviceError naming what is wrong.
BoardInfo parseIdentifyReply(const BoardReply& reply);
// Mean ADC counts "<drop> <thru>" (READ) or "<count> d,t ..." (SWEEP).
Reading parseReadReply(const BoardReply& reply);
std::vector<Reading> parseSweepReply(const BoardReply& reply, int expectedCount);
// FETCH's "<state> <captured> <first> [<4 characters per point>]", readings in ADC counts.
CaptureChunk parseFetchReply(const BoardReply& reply);

struct BoardOptions {
    std::chrono::milliseconds replyTimeout{1000};  // per attempt, plus the on-board time of a sweep
    int attempts = 3;                              // per request, then DeviceError
    int samplesPerRead = 16;                       // averaged by the board per reading
};

class BoardClient {
public:
    // Identifies the board (a stale watchdog trip from an earlier session is acknowledged).
    BoardClient(std::unique_ptr<Transport> transport, const BoardOptions& options = {});

    const BoardInfo& info() const { return info_; }
    std::string port() const { return transport_->name(); }

    // Codes are checked against info().codeLimit before anything is sent
    // (InputError); the board would refuse them too.
    void setCode(int channel, int code);
    void setCodes(const std::vector<int>& codes);  // all at once (LDAC)
    std::vector<int> codes();                      // as applied on the board
    // Averages samplesPerRead conversions; ADC volts.
    Reading read();
    // setCodes and read in one round trip (SETREAD).
    Reading setCodesAndRead(const std::vector<int>& codes);
    // Steps `channel` from..to (step 1, either direction) on board; one reading per code, ADC volts.
    std::vector<Reading> sweep(int channel, int from, int to, int step = 1);
    // Triggered capture (PROTOCOL.md): arm for `points` trigger edges, each
    // averaging `samples` conversions, ending by itself after `timeout`; then
    // fetch what has been taken (at most 256 points a reply); disarm to stop early.
    void armCapture(int points, int samples, std::chrono::milliseconds timeout);
    CaptureChunk fetchCapture(int first, int maxPoints = 256);
    void disarmCapture();
    void safe();                                   // every heater to 0 V
    void setWatchdogMs(int ms);                    // 0: off
    void ping();

    // Requests sent and answered (one round trip each), retries included.
    long roundTrips() const { return roundTrips_; }
    double countsToVolts(double counts) const;
    void close() { transport_->close(); }

private:
    BoardReply request(const std::string& command, std::chrono::milliseconds extraTime = {},
                       size_t maxReplyBytes = 512);
    void checkCode(int channel, int code) const;
    std::string codeList(const std::vector<int>& codes) const;  // " c0 c1 ...", checked

    std::unique_ptr<Transport> transport_;
    BoardOptions options_;
    BoardInfo info_;
    std::uint32_t nextTag_ = 1;
    long roundTrips_ = 0;
};

}  // namespace ringalign::devices
