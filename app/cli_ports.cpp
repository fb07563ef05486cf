// `ringalign ports`: the serial ports this machine has (libserialport's list).
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli_app.hpp"
#include "transport.hpp"

namespace ringalign::cli {

namespace {

int run(bool json) {
    const auto ports = devices::listSerialPorts();
    if (json) {
        nlohmann::json list = nlohmann::json::array();
        for (const auto& p : ports) {
            nlohmann::json entry{{"path", p.path}, {"description", p.description}};
            entry["usb_vid"] = p.usbVendorId >= 0 ? nlohmann::json(p.usbVendorId) : nlohmann::json(nullptr);
            entry["usb_pid"] = p.usbProductId >= 0 ? nlohmann::json(p.usbProductId) : nlohmann::json(nullptr);
            list.push_back(entry);
        }
        std::cout << list.dump() << std::endl;
        return kExitOk;
    }
    if (ports.empty()) std::cout << "no serial ports found\n";
    for (const auto& p : ports) {
        std::cout << p.path;
        if (p.usbVendorId >= 0) {
            char id[16];
            std::snprintf(id, sizeof id, "%04x:%04x", p.usbVendorId & 0xffff, p.usbProductId & 0xffff);
            std::cout << "  USB " << id;
        }
        if (!p.description.empty()) std::cout << "  " << p.description;
        std::cout << '\n';
    }
    return kExitOk;
}

}  // namespace

Command addPortsCommand(CLI::App& root) {
    auto json = std::make_shared<bool>(false);
    CLI::App* c = root.add_subcommand(
        "ports",
        "List the serial ports libserialport finds: path, USB VID:PID, description (pseudo-terminals are not "
        "listed: open them by path)");
    c->add_flag("--json", *json, "Print a JSON array of {path, description, usb_vid, usb_pid} (null when not USB)");
    c->footer(kExitCodesHelp);
    return {c, [json] { return runReportingErrors("ports", [&] { return run(*json); }); }};
}

}  // namespace ringalign::cli
