#include "session_result.hpp"

#include "json_fields.hpp"
#include "session.hpp"

namespace ringalign {

using nlohmann::json;

namespace {

bool optionalBool(const json& object, const char* key, const std::string& origin) {
    if (!object.contains(key)) return false;
    const json& v = object[key];
    if (!v.is_boolean()) throw InputError(origin + ": field '" + key + "' must be true or false");
    return v.get<bool>();
}

std::vector<double> optionalNumbers(const json& object, const char* key, const std::string& origin) {
    if (!object.contains(key) || object[key].is_null()) return {};
    return json_fields::numbers(object, key, origin);
}

std::string optionalString(const json& object, const char* key, const std::string& origin) {
    if (!object.contains(key) || object[key].is_null()) return {};
    const json& v = object[key];
    if (!v.is_string()) throw InputError(origin + ": field '" + key + "' must be a string");
    return v.get<std::string>();
}

}  // namespace

SessionResult sessionResultFromJson(const json& result, const std::string& origin) {
    SessionResult r;
    if (result.is_null()) return r;
    if (!result.is_object()) throw InputError(origin + ": expected a JSON object or null");
    r.present = true;
    r.success = optionalBool(result, "success", origin);
    r.aborted = optionalBool(result, "aborted", origin);
    r.codes = optionalNumbers(result, "codes", origin);
    r.voltagesV = optionalNumbers(result, "voltages_v", origin);
    r.error = optionalString(result, "error", origin);
    if (result.contains("limits") && !result["limits"].is_null()) {
        const json& limits = result["limits"];
        if (!limits.is_array()) throw InputError(origin + ": field 'limits' must be an array");
        for (size_t i = 0; i < limits.size(); ++i) {
            const std::string where = origin + ": limits[" + std::to_string(i) + "]";
            r.limits.push_back({json_fields::integer(limits[i], "ring", where),
                                json_fields::number(limits[i], "limit_v", where),
                                json_fields::number(limits[i], "full_fsr_v", where)});
        }
    }
    return r;
}

SessionResult sessionResult(const Session& session) { return sessionResultFromJson(session.result, "session: result"); }

}  // namespace ringalign
