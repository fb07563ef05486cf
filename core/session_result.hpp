#pragma once
// A session's `result` as typed data, for readers that show it (the window):
// parsed once, every field checked, so no reader digs through raw JSON.
// Every field is optional (a journal cut off early has no result yet, a hold
// writes no `success`); a field of the wrong type is an InputError naming it.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace ringalign {

struct Session;

struct SessionResult {
    // A ring the heater voltage limit kept from resonance (the run's `limits`).
    struct Limit {
        int ring = 0;           // 1-based, as messages name it
        double limitV = 0;      // the configured limit
        double fullFsrV = 0;    // the voltage its heater needs for one whole FSR
    };

    bool present = false;           // the session holds a result object at all
    bool success = false;           // aligned (false when not said)
    bool aborted = false;
    std::vector<double> codes;      // the heaters at the end; empty when not recorded
    std::vector<double> voltagesV;  // the same in volts; empty when not recorded
    std::string error;              // why the run ended early; "" none
    std::vector<Limit> limits;
};

// `origin` (the session's path, or "session") prefixes every error:
// "s.json: result: field 'codes' must hold only numbers". A null result is
// an absent one (present false); anything else but an object is an error.
SessionResult sessionResultFromJson(const nlohmann::json& result, const std::string& origin);
// The result of `session` (its `result` field), origin "session: result".
SessionResult sessionResult(const Session& session);

}  // namespace ringalign
