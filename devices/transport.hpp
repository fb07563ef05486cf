#pragma once
// A byte link to an instrument: a real serial port (libserialport) or a
// pseudo-terminal (termios fd; the emulator and the tests): libserialport
// cannot open ptys (no modem-control ioctls), hence two back ends.
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "objective.hpp"  // DeviceError

namespace ringalign::devices {

// The link is gone (device unplugged, peer closed): not a slow device.
class LinkClosed : public DeviceError {
public:
    using DeviceError::DeviceError;
};
// No complete reply within the timeout.
class LinkTimeout : public DeviceError {
public:
    using DeviceError::DeviceError;
};

enum class FlowControl { None, Hardware, Software };

struct SerialSettings {
    int baud = 115200;            // never 1200: that erases an Arduino Due
    FlowControl flow = FlowControl::None;
};

// One line on a link, as the host sent or received it (the terminator and a
// trailing \r stripped): what the GUI's log shows of "what the devices said".
enum class TrafficDirection { HostToDevice, DeviceToHost };
struct TrafficLine {
    std::chrono::system_clock::time_point time;  // wall clock: shown next to the log's other lines
    std::string role;                            // "board", "laser"
    TrafficDirection direction = TrafficDirection::HostToDevice;
    std::string line;                            // whole, even a ~4 KB SWEEP reply
};
// Called in the thread doing the I/O (the station's worker), inside the round
// trip: must be thread-safe and quick (buffer the line, never block on a GUI).
using TrafficObserver = std::function<void(const TrafficLine&)>;

class Transport {
public:
    virtual ~Transport() = default;
    // Every line written and every complete line read from now on goes to
    // `observer` (empty: none; then a line costs one branch). Set it before
    // the link is used from another thread.
    void setTrafficObserver(TrafficObserver observer, std::string role) {
        traffic_ = std::move(observer);
        trafficRole_ = std::move(role);
    }
    virtual std::string name() const = 0;
    virtual void write(const std::string& bytes, std::chrono::milliseconds timeout) = 0;
    // Reads up to and including `terminator`; at most maxLength bytes (longer:
    // DeviceError). Throws LinkTimeout or LinkClosed.
    virtual std::string readLine(char terminator, std::chrono::milliseconds timeout, size_t maxLength = 4096) = 0;
    // Reads exactly `count` bytes (binary data: a terminator inside is data). Throws LinkTimeout or LinkClosed.
    virtual std::string readBytes(size_t count, std::chrono::milliseconds timeout) = 0;
    // Drops whatever has arrived and not been read (resynchronising after garbage).
    virtual void discardInput() = 0;
    virtual void close() = 0;

protected:
    void reportTraffic(TrafficDirection direction, const std::string& bytes) const {
        if (traffic_) reportTrafficLine(direction, bytes);
    }

private:
    void reportTrafficLine(TrafficDirection direction, const std::string& bytes) const;
    TrafficObserver traffic_;
    std::string trafficRole_;
};

// Picks the back end: ptys (and anything libserialport cannot open) via termios,
// real ports via libserialport. Throws DeviceError with a clear reason.
std::unique_ptr<Transport> openTransport(const std::string& path, const SerialSettings& settings);

struct PortInfo {
    std::string path;
    std::string description;
    int usbVendorId = -1, usbProductId = -1;  // -1: not USB
};
std::vector<PortInfo> listSerialPorts();

// Bytes fit for an error message: \n, \r and non-printables escaped, at most
// maxLength input bytes shown ("..." after).
std::string printableBytes(const std::string& bytes, size_t maxLength = 60);

// --- The back ends, for callers that must pick one (tests, the emulator) ---

// termios over a path: a pty, a symlink to one, or a tty libserialport cannot open.
std::unique_ptr<Transport> openTermiosTransport(const std::string& path, const SerialSettings& settings);
// libserialport, exclusive open, 8N1: real ports only (it cannot open ptys).
std::unique_ptr<Transport> openSerialPortTransport(const std::string& path, const SerialSettings& settings);
// Takes ownership of an open, non-blocking-capable fd (e.g. a pty master in the
// emulator) and closes it on close()/destruction.
std::unique_ptr<Transport> adoptFdTransport(int fd, const std::string& name);

// Line I/O over a file descriptor with poll(): the shared part of both back ends.
// Hang-up (POLLHUP, EIO, read() == 0) is LinkClosed, never a timeout.
class FdTransport : public Transport {
public:
    FdTransport(int fd, std::string name) : fd_(fd), name_(std::move(name)) {}
    ~FdTransport() override;
    std::string name() const override { return name_; }
    void write(const std::string& bytes, std::chrono::milliseconds timeout) override;
    std::string readLine(char terminator, std::chrono::milliseconds timeout, size_t maxLength = 4096) override;
    std::string readBytes(size_t count, std::chrono::milliseconds timeout) override;
    void discardInput() override;
    void close() override;
    int fd() const { return fd_; }
    // Whatever bytes arrive within `timeout` (possibly none): the device side
    // of the emulator feeds them to a byte-wise parser. Throws LinkClosed.
    std::string readAvailable(std::chrono::milliseconds timeout);

protected:
    // Raw non-blocking I/O once poll() says ready; return bytes moved, 0 on
    // end-of-file, -1 with errno set. libserialport overrides them.
    virtual long readSome(char* buffer, size_t size);
    virtual long writeSome(const char* buffer, size_t size);
    virtual void closeHandle();
    int fd_ = -1;

private:
    // Waits until more bytes arrive (appended to pending_); false at the deadline.
    bool readMore(std::chrono::steady_clock::time_point deadline);
    std::string name_;
    std::string pending_;  // bytes read past the last returned line
};

}  // namespace ringalign::devices
