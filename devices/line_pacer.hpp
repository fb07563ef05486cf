#pragma once
// A serial line's pace for the emulator: 10 bits per byte (start, 8 data,
// stop: 8N1) at the line's baud rate, each direction on its own (full duplex).
// Times measured through the emulator are then what the real links give.
#include <chrono>
#include <string>
#include <thread>

#include "transport.hpp"

namespace ringalign::devices {

class LinePacer {
public:
    using Clock = std::chrono::steady_clock;
    // baud <= 0: no pacing (bytes pass at once).
    explicit LinePacer(int baud = 0) : baud_(baud) {}
    int baud() const { return baud_; }

    // When `bytes` more bytes will have passed the line, starting now or when
    // the bytes before them have (the line is never faster than its baud rate).
    Clock::time_point reserve(size_t bytes) {
        const auto now = Clock::now();
        if (baud_ <= 0) return now;
        if (free_ < now) free_ = now;
        free_ += std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(10.0 * bytes / baud_));
        return free_;
    }

    // Writes `bytes` as the line would deliver them: in pieces of a few
    // milliseconds, each handed over when its last byte has passed.
    void write(FdTransport& link, const std::string& bytes, std::chrono::milliseconds timeout) {
        if (baud_ <= 0) {
            link.write(bytes, timeout);
            return;
        }
        const size_t piece = std::max<size_t>(1, static_cast<size_t>(baud_ / 10 / 250));  // ~4 ms of bytes
        for (size_t at = 0; at < bytes.size(); at += piece) {
            const std::string part = bytes.substr(at, piece);
            std::this_thread::sleep_until(reserve(part.size()));
            link.write(part, timeout);
        }
    }

private:
    int baud_;
    Clock::time_point free_{};
};

}  // namespace ringalign::devices
