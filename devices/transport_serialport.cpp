// The libserialport back end (real ports), port listing, and openTransport,
// which sends ptys to termios (libserialport 0.1.1 cannot open them).
#include <fcntl.h>
#include <libserialport.h>
#include <sys/file.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>

#include "transport.hpp"

namespace ringalign::devices {

namespace {

std::string spError(const std::string& path, const std::string& what) {
    char* message = sp_last_error_message();
    std::string text = path + ": " + what + (message ? std::string(": ") + message : std::string());
    if (message) sp_free_error_message(message);
    return text;
}

class SerialPortTransport : public FdTransport {
public:
    SerialPortTransport(sp_port* port, int fd, const std::string& path) : FdTransport(fd, path), port_(port) {}
    ~SerialPortTransport() override { SerialPortTransport::close(); }
    void close() override {
        if (!port_) return;
        sp_close(port_);
        sp_free_port(port_);
        port_ = nullptr;
        fd_ = -1;  // sp_close closed it
    }

protected:
    long readSome(char* buffer, size_t size) override {
        const int n = sp_nonblocking_read(port_, buffer, size);
        if (n < 0) errno = EIO;
        return n;  // 0 after poll() reported readable: the device is gone (an unplugged port reads 0 bytes)
    }
    long writeSome(const char* buffer, size_t size) override {
        const int n = sp_nonblocking_write(port_, buffer, size);
        if (n < 0) errno = EIO;
        if (n == 0) errno = EAGAIN;
        return n == 0 ? -1 : n;
    }
    void closeHandle() override {}  // close() owns the handle

private:
    sp_port* port_;
};

bool isPseudoTerminal(const std::string& resolved) {
    return resolved.rfind("/dev/pts/", 0) == 0 || resolved == "/dev/ptmx" || resolved.rfind("/dev/pty", 0) == 0;
}

}  // namespace

std::unique_ptr<Transport> openSerialPortTransport(const std::string& path, const SerialSettings& settings) {
    if (settings.baud == 1200)
        throw DeviceError(path + ": refusing 1200 baud (it erases and resets an Arduino Due)");
    if (settings.baud <= 0) throw DeviceError(path + ": invalid baud rate " + std::to_string(settings.baud));
    sp_port* port = nullptr;
    if (sp_get_port_by_name(path.c_str(), &port) != SP_OK) throw DeviceError(spError(path, "no such serial port"));
    if (sp_open(port, SP_MODE_READ_WRITE) != SP_OK) {
        const std::string message = spError(path, "cannot open");
        sp_free_port(port);
        throw DeviceError(message);
    }
    int fd = -1;
    sp_get_port_handle(port, &fd);
    auto transport = std::make_unique<SerialPortTransport>(port, fd, path);
    // Exclusive: no second program (or second ringalign) on the same instrument.
    if (fd >= 0 && (::flock(fd, LOCK_EX | LOCK_NB) != 0 || ::ioctl(fd, TIOCEXCL) != 0))
        throw DeviceError(path + ": port is in use by another program");
    const sp_flowcontrol flow = settings.flow == FlowControl::Hardware   ? SP_FLOWCONTROL_RTSCTS
                                : settings.flow == FlowControl::Software ? SP_FLOWCONTROL_XONXOFF
                                                                         : SP_FLOWCONTROL_NONE;
    if (sp_set_baudrate(port, settings.baud) != SP_OK || sp_set_bits(port, 8) != SP_OK ||
        sp_set_parity(port, SP_PARITY_NONE) != SP_OK || sp_set_stopbits(port, 1) != SP_OK ||
        sp_set_flowcontrol(port, flow) != SP_OK)
        throw DeviceError(spError(path, "cannot configure " + std::to_string(settings.baud) + " baud 8N1"));
    sp_flush(port, SP_BUF_BOTH);
    return transport;
}

std::unique_ptr<Transport> openTransport(const std::string& path, const SerialSettings& settings) {
    if (path.empty()) throw DeviceError("no port given");
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) throw DeviceError(path + ": no such port (" + std::strerror(errno) + ")");
    if (!S_ISCHR(st.st_mode)) throw DeviceError(path + ": not a serial port (not a character device)");
    char resolved[PATH_MAX];
    const std::string real = ::realpath(path.c_str(), resolved) ? std::string(resolved) : path;
    if (isPseudoTerminal(real)) return openTermiosTransport(path, settings);
    sp_port* probe = nullptr;
    const bool known = sp_get_port_by_name(real.c_str(), &probe) == SP_OK;
    if (probe) sp_free_port(probe);
    // A tty libserialport does not know (some on-board UARTs): plain termios.
    return known ? openSerialPortTransport(real, settings) : openTermiosTransport(path, settings);
}

std::vector<PortInfo> listSerialPorts() {
    std::vector<PortInfo> out;
    sp_port** ports = nullptr;
    if (sp_list_ports(&ports) != SP_OK) throw DeviceError(spError("serial ports", "cannot list"));
    for (int i = 0; ports[i]; ++i) {
        PortInfo info;
        const char* name = sp_get_port_name(ports[i]);
        const char* description = sp_get_port_description(ports[i]);
        info.path = name ? name : "";
        info.description = description ? description : "";
        if (sp_get_port_transport(ports[i]) == SP_TRANSPORT_USB) {
            int vid = -1, pid = -1;
            if (sp_get_port_usb_vid_pid(ports[i], &vid, &pid) == SP_OK) {
                info.usbVendorId = vid;
                info.usbProductId = pid;
            }
        }
        out.push_back(std::move(info));
    }
    sp_free_port_list(ports);
    return out;
}

}  // namespace ringalign::devices
