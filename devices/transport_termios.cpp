// The termios back end (ptys, symlinks to them) and the poll()-based line I/O
// both back ends share. Finite timeouts everywhere; a hang-up is LinkClosed.
#include <fcntl.h>
#include <poll.h>
#include <sys/file.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "transport.hpp"

namespace ringalign::devices {

namespace {

using Clock = std::chrono::steady_clock;

int remainingMs(Clock::time_point deadline) {
    const auto left = std::chrono::duration_cast<std::chrono::microseconds>(deadline - Clock::now()).count();
    if (left <= 0) return 0;
    return static_cast<int>((left + 999) / 1000);  // round up: never spin on a sub-millisecond remainder
}

speed_t termiosSpeed(int baud, const std::string& path) {
    switch (baud) {
        case 9600: return B9600;
        case 19200: return B19200;
        case 38400: return B38400;
        case 57600: return B57600;
        case 115200: return B115200;
        case 230400: return B230400;
        case 460800: return B460800;
        case 921600: return B921600;
        default: break;
    }
    if (baud == 1200) throw DeviceError(path + ": refusing 1200 baud (it erases and resets an Arduino Due)");
    throw DeviceError(path + ": unsupported baud rate " + std::to_string(baud));
}

}  // namespace

void Transport::reportTrafficLine(TrafficDirection direction, const std::string& bytes) const {
    size_t length = bytes.size();
    while (length > 0 && (bytes[length - 1] == '\n' || bytes[length - 1] == '\r')) --length;
    traffic_(TrafficLine{std::chrono::system_clock::now(), trafficRole_, direction, bytes.substr(0, length)});
}

FdTransport::~FdTransport() { FdTransport::close(); }

void FdTransport::closeHandle() {
    if (fd_ >= 0) ::close(fd_);
}

void FdTransport::close() {
    if (fd_ < 0) return;
    closeHandle();
    fd_ = -1;
}

long FdTransport::readSome(char* buffer, size_t size) { return ::read(fd_, buffer, size); }
long FdTransport::writeSome(const char* buffer, size_t size) { return ::write(fd_, buffer, size); }

void FdTransport::write(const std::string& bytes, std::chrono::milliseconds timeout) {
    if (fd_ < 0) throw LinkClosed(name_ + ": link is closed");
    const auto deadline = Clock::now() + timeout;
    size_t done = 0;
    while (done < bytes.size()) {
        pollfd p{fd_, POLLOUT, 0};
        const int r = ::poll(&p, 1, remainingMs(deadline));
        if (r < 0) {
            if (errno == EINTR) continue;
            throw DeviceError(name_ + ": poll failed: " + std::strerror(errno));
        }
        if (r == 0) throw LinkTimeout(name_ + ": could not send within " + std::to_string(timeout.count()) + " ms");
        if (p.revents & (POLLHUP | POLLERR | POLLNVAL)) throw LinkClosed(name_ + ": link closed (hang-up)");
        const long n = writeSome(bytes.data() + done, bytes.size() - done);
        if (n < 0) {
            if (errno == EAGAIN || errno == EINTR) continue;
            if (errno == EIO || errno == EPIPE || errno == ENXIO || errno == ENODEV)
                throw LinkClosed(name_ + ": link closed (" + std::strerror(errno) + ")");
            throw DeviceError(name_ + ": write failed: " + std::strerror(errno));
        }
        done += static_cast<size_t>(n);
    }
    reportTraffic(TrafficDirection::HostToDevice, bytes);
}

bool FdTransport::readMore(std::chrono::steady_clock::time_point deadline) {
    for (;;) {
        const int waitMs = remainingMs(deadline);
        if (waitMs == 0) return false;
        pollfd p{fd_, POLLIN, 0};
        const int r = ::poll(&p, 1, waitMs);
        if (r < 0) {
            if (errno == EINTR) continue;
            throw DeviceError(name_ + ": poll failed: " + std::strerror(errno));
        }
        if (r == 0) continue;
        if (p.revents & POLLNVAL) throw LinkClosed(name_ + ": link closed (invalid descriptor)");
        if (p.revents & POLLIN) {
            char buffer[512];
            const long n = readSome(buffer, sizeof buffer);
            if (n > 0) {
                pending_.append(buffer, static_cast<size_t>(n));
                return true;
            }
            if (n == 0) throw LinkClosed(name_ + ": link closed (end of file)");
            if (errno == EAGAIN || errno == EINTR) continue;
            if (errno == EIO || errno == ENXIO || errno == ENODEV)
                throw LinkClosed(name_ + ": link closed (" + std::strerror(errno) + ")");
            throw DeviceError(name_ + ": read failed: " + std::strerror(errno));
        }
        if (p.revents & (POLLHUP | POLLERR)) throw LinkClosed(name_ + ": link closed (hang-up)");
    }
}

std::string FdTransport::readLine(char terminator, std::chrono::milliseconds timeout, size_t maxLength) {
    if (fd_ < 0) throw LinkClosed(name_ + ": link is closed");
    const auto deadline = Clock::now() + timeout;
    for (;;) {
        const auto end = pending_.find(terminator);
        if (end != std::string::npos && end < maxLength) {
            std::string line = pending_.substr(0, end + 1);
            pending_.erase(0, end + 1);
            reportTraffic(TrafficDirection::DeviceToHost, line);
            return line;
        }
        if (pending_.size() >= maxLength) {
            pending_.clear();  // resynchronise on the next terminator
            throw DeviceError(name_ + ": reply longer than " + std::to_string(maxLength) + " bytes");
        }
        if (!readMore(deadline))
            throw LinkTimeout(name_ + ": no complete reply within " + std::to_string(timeout.count()) + " ms" +
                              (pending_.empty() ? "" : " (partial: \"" + printableBytes(pending_) + "\")"));
    }
}

std::string FdTransport::readBytes(size_t count, std::chrono::milliseconds timeout) {
    if (fd_ < 0) throw LinkClosed(name_ + ": link is closed");
    const auto deadline = Clock::now() + timeout;
    while (pending_.size() < count)
        if (!readMore(deadline))
            throw LinkTimeout(name_ + ": " + std::to_string(pending_.size()) + " of " + std::to_string(count) +
                              " bytes within " + std::to_string(timeout.count()) + " ms");
    std::string bytes = pending_.substr(0, count);
    pending_.erase(0, count);
    reportTraffic(TrafficDirection::DeviceToHost, "(" + std::to_string(count) + " bytes of binary data)");
    return bytes;
}

std::string FdTransport::readAvailable(std::chrono::milliseconds timeout) {
    if (fd_ < 0) throw LinkClosed(name_ + ": link is closed");
    std::string out;
    out.swap(pending_);
    if (!out.empty()) return out;
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(timeout.count()));
    if (r <= 0) return out;
    if (p.revents & POLLNVAL) throw LinkClosed(name_ + ": link closed (invalid descriptor)");
    if (p.revents & POLLIN) {
        char buffer[512];
        const long n = readSome(buffer, sizeof buffer);
        if (n > 0) return std::string(buffer, static_cast<size_t>(n));
        if (n == 0 || errno == EIO || errno == ENXIO || errno == ENODEV)
            throw LinkClosed(name_ + ": link closed");
        return out;
    }
    if (p.revents & (POLLHUP | POLLERR)) throw LinkClosed(name_ + ": link closed (hang-up)");
    return out;
}

void FdTransport::discardInput() {
    pending_.clear();
    if (fd_ < 0) return;
    ::tcflush(fd_, TCIFLUSH);  // fails harmlessly on non-terminals
    for (;;) {  // and whatever the flush did not reach
        pollfd p{fd_, POLLIN, 0};
        if (::poll(&p, 1, 0) <= 0 || !(p.revents & POLLIN)) return;
        char buffer[512];
        if (readSome(buffer, sizeof buffer) <= 0) return;
    }
}

std::string printableBytes(const std::string& bytes, size_t maxLength) {
    std::string out;
    for (unsigned char c : bytes.substr(0, maxLength)) {
        if (c == '\n') out += "\\n";
        else if (c == '\r') out += "\\r";
        else if (c >= 32 && c < 127) out += static_cast<char>(c);
        else out += "\\x" + std::string(1, "0123456789abcdef"[c >> 4]) + "0123456789abcdef"[c & 15];
    }
    if (bytes.size() > maxLength) out += "...";
    return out;
}

std::unique_ptr<Transport> adoptFdTransport(int fd, const std::string& name) {
    if (fd < 0) throw DeviceError(name + ": invalid file descriptor");
    const int flags = ::fcntl(fd, F_GETFL);
    if (flags >= 0) ::fcntl(fd, F_SETFL, flags | O_NONBLOCK);
    return std::make_unique<FdTransport>(fd, name);
}

std::unique_ptr<Transport> openTermiosTransport(const std::string& path, const SerialSettings& settings) {
    const speed_t speed = termiosSpeed(settings.baud, path);
    const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
        const int e = errno;
        if (e == ENOENT) throw DeviceError(path + ": no such port");
        throw DeviceError(path + ": cannot open: " + std::strerror(e));
    }
    auto transport = std::make_unique<FdTransport>(fd, path);
    if (!::isatty(fd)) throw DeviceError(path + ": not a terminal (serial port or pty)");
    // Exclusive among cooperating programs (advisory, released on close).
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) throw DeviceError(path + ": port is in use by another program");
    termios tio{};
    if (::tcgetattr(fd, &tio) != 0) throw DeviceError(path + ": cannot read terminal settings: " + std::strerror(errno));
    ::cfmakeraw(&tio);
    tio.c_cflag |= CLOCAL | CREAD;
    tio.c_cflag &= ~(CSIZE | PARENB | CSTOPB | CRTSCTS);
    tio.c_cflag |= CS8;
    tio.c_iflag &= ~(IXON | IXOFF | IXANY);
    if (settings.flow == FlowControl::Hardware) tio.c_cflag |= CRTSCTS;
    if (settings.flow == FlowControl::Software) tio.c_iflag |= IXON | IXOFF;
    tio.c_cc[VMIN] = 0;
    tio.c_cc[VTIME] = 0;
    ::cfsetispeed(&tio, speed);
    ::cfsetospeed(&tio, speed);
    if (::tcsetattr(fd, TCSANOW, &tio) != 0)
        throw DeviceError(path + ": cannot set raw mode: " + std::strerror(errno));
    ::tcflush(fd, TCIOFLUSH);  // nothing stale from before we opened
    return transport;
}

}  // namespace ringalign::devices
