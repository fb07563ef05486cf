// The drift options shared by align --sim, emulate and hold.
#include "cli_app.hpp"
#include "error.hpp"

namespace ringalign::cli {

void DriftOptions::addTo(CLI::App& command, const std::string& group) {
    command
        .add_option("--drift", profile,
                    "The chip's temperature against time: ramp:K_PER_S, sine:AMPLITUDE_K:PERIOD_S, "
                    "walk:K_PER_SQRT_S or step:K[:AT_S] (step default at 1 s); every ring moves about "
                    "0.08 nm/K (default: none)")
        ->type_name("PROFILE")
        ->check(CLI::Validator(
            [](std::string& text) {
                try {
                    parseDriftProfile(text);
                } catch (const InputError& e) {
                    return std::string(e.what());
                }
                return std::string();
            },
            ""))
        ->group(group);
    command.add_option("--laser-drift", laserNmPerS, "The laser's wavelength drifting at this rate, nm/s")
        ->type_name("NM_PER_S")
        ->check(numberIn(-1000, 1000))
        ->capture_default_str()
        ->group(group);
    command.add_option("--drift-seed", seed, "Seed of the random walk")
        ->type_name("N")
        ->capture_default_str()
        ->group(group);
}

DriftProfile DriftOptions::make() const {
    DriftProfile p = parseDriftProfile(profile);
    p.laserDriftNmPerS = laserNmPerS;
    return p;
}

CLI::Option* addReadTimeOption(CLI::App& command, double& readTimeUs, const std::string& group) {
    return command.add_option("--read-time-us", readTimeUs, "Simulated time one read takes, us")
        ->type_name("T")
        ->check(numberIn(0, 1e6))
        ->capture_default_str()
        ->group(group);
}

}  // namespace ringalign::cli
