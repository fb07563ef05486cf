#include "drift.hpp"

#include <cmath>
#include <sstream>
#include <vector>

#include "error.hpp"

namespace ringalign {

namespace {

const char* const kForms = "ramp:K_PER_S, sine:AMPLITUDE_K:PERIOD_S, walk:K_PER_SQRT_S or step:K[:AT_S]";

std::vector<std::string> splitColons(const std::string& text) {
    std::vector<std::string> parts;
    std::string part;
    std::istringstream in(text);
    while (std::getline(in, part, ':')) parts.push_back(part);
    if (!text.empty() && text.back() == ':') parts.emplace_back();
    return parts;
}

double numberField(const std::string& text, const std::string& what, const std::string& whole) {
    size_t used = 0;
    double v = 0;
    try {
        v = std::stod(text, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    if (text.empty() || used != text.size() || !std::isfinite(v))
        throw InputError("drift '" + whole + "': " + what + " '" + text + "' is not a number");
    return v;
}

}  // namespace

std::string DriftProfile::text() const {
    std::ostringstream s;
    switch (kind) {
        case Kind::None: s << "none"; break;
        case Kind::Ramp: s << "ramp:" << rateKPerS; break;
        case Kind::Sine: s << "sine:" << amplitudeK << ':' << periodS; break;
        case Kind::Walk: s << "walk:" << walkKPerSqrtS; break;
        case Kind::Step: s << "step:" << stepK << ':' << stepAtS; break;
    }
    return s.str();
}

DriftProfile parseDriftProfile(const std::string& text) {
    DriftProfile p;
    if (text.empty() || text == "none") return p;
    const std::vector<std::string> parts = splitColons(text);
    const std::string& kind = parts[0];
    auto needFields = [&](size_t least, size_t most) {
        const size_t given = parts.size() - 1;
        if (given < least || given > most)
            throw InputError("drift '" + text + "': '" + kind + "' takes " +
                             (least == most ? std::to_string(least) : std::to_string(least) + " or " +
                                                                          std::to_string(most)) +
                             " number" + (most > 1 ? "s" : "") + " (forms: " + kForms + ")");
    };
    if (kind == "ramp") {
        needFields(1, 1);
        p.kind = DriftProfile::Kind::Ramp;
        p.rateKPerS = numberField(parts[1], "rate (K/s)", text);
    } else if (kind == "sine") {
        needFields(2, 2);
        p.kind = DriftProfile::Kind::Sine;
        p.amplitudeK = numberField(parts[1], "amplitude (K)", text);
        p.periodS = numberField(parts[2], "period (s)", text);
        if (!(p.periodS > 0)) throw InputError("drift '" + text + "': the period must be positive seconds");
    } else if (kind == "walk") {
        needFields(1, 1);
        p.kind = DriftProfile::Kind::Walk;
        p.walkKPerSqrtS = numberField(parts[1], "strength (K/sqrt(s))", text);
        if (p.walkKPerSqrtS < 0) throw InputError("drift '" + text + "': the walk's strength must be zero or positive");
    } else if (kind == "step") {
        needFields(1, 2);
        p.kind = DriftProfile::Kind::Step;
        p.stepK = numberField(parts[1], "step (K)", text);
        if (parts.size() > 2) p.stepAtS = numberField(parts[2], "time (s)", text);
        if (p.stepAtS < 0) throw InputError("drift '" + text + "': the step's time must be zero or positive seconds");
    } else {
        throw InputError("drift '" + text + "': unknown profile '" + kind + "' (forms: " + kForms + ")");
    }
    return p;
}

ChipTemperature::ChipTemperature(DriftProfile profile, std::uint64_t seed) : profile_(profile), rng_(seed) {
    advanceTo(0.0);
}

double ChipTemperature::advanceTo(double tS) {
    if (!(tS >= timeS_)) tS = timeS_;  // time never runs back (nor becomes NaN)
    const double dt = tS - timeS_;
    timeS_ = tS;
    const DriftProfile& p = profile_;
    switch (p.kind) {
        case DriftProfile::Kind::None: changeK_ = 0; break;
        case DriftProfile::Kind::Ramp: changeK_ = p.rateKPerS * tS; break;
        case DriftProfile::Kind::Sine: changeK_ = p.amplitudeK * std::sin(2.0 * M_PI * tS / p.periodS); break;
        case DriftProfile::Kind::Walk:
            if (dt > 0) walkK_ += p.walkKPerSqrtS * std::sqrt(dt) * gauss_(rng_);
            changeK_ = walkK_;
            break;
        case DriftProfile::Kind::Step: changeK_ = tS >= p.stepAtS ? p.stepK : 0.0; break;
    }
    return changeK_;
}

}  // namespace ringalign
