// A session's result as typed data: every field read, absent ones defaulted,
// wrong types refused with the field named; a session file with a malformed
// result does not open.
#include <gtest/gtest.h>

#include "error.hpp"
#include "session.hpp"
#include "session_result.hpp"

using namespace ringalign;
using nlohmann::json;

namespace {

std::string errorOf(const json& result) {
    try {
        sessionResultFromJson(result, "s.json: result");
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST(SessionResult, ReadsEveryFieldOfARunsResult) {
    const json result = {{"success", false},
                         {"aborted", true},
                         {"codes", {12, 200.5, 0}},
                         {"voltages_v", {0.1, 1.7, 0}},
                         {"error", "board: no reply"},
                         {"reads", 420},
                         {"limits", {{{"ring", 3}, {"limit_v", 2.0}, {"full_fsr_v", 2.61}, {"at", "limit"}}}}};
    const SessionResult r = sessionResultFromJson(result, "s.json: result");
    EXPECT_TRUE(r.present);
    EXPECT_FALSE(r.success);
    EXPECT_TRUE(r.aborted);
    EXPECT_EQ(r.codes, (std::vector<double>{12, 200.5, 0}));
    EXPECT_EQ(r.voltagesV, (std::vector<double>{0.1, 1.7, 0}));
    EXPECT_EQ(r.error, "board: no reply");
    ASSERT_EQ(r.limits.size(), 1u);
    EXPECT_EQ(r.limits[0].ring, 3);
    EXPECT_DOUBLE_EQ(r.limits[0].limitV, 2.0);
    EXPECT_DOUBLE_EQ(r.limits[0].fullFsrV, 2.61);
    EXPECT_TRUE(sessionResultFromJson({{"success", true}}, "r").success);
}

TEST(SessionResult, MissingFieldsAreDefaultsAndNullIsNoResult) {
    const SessionResult none = sessionResultFromJson(json(), "r");
    EXPECT_FALSE(none.present);
    EXPECT_FALSE(none.success);
    EXPECT_TRUE(none.codes.empty());

    // a hold's result has no success; a journal's partial result may lack codes
    const SessionResult partial = sessionResultFromJson({{"reads", 3}, {"error", nullptr}}, "r");
    EXPECT_TRUE(partial.present);
    EXPECT_FALSE(partial.success);
    EXPECT_FALSE(partial.aborted);
    EXPECT_TRUE(partial.codes.empty());
    EXPECT_TRUE(partial.voltagesV.empty());
    EXPECT_EQ(partial.error, "");
    EXPECT_TRUE(partial.limits.empty());
}

TEST(SessionResult, MalformedFieldsAreRefusedByName) {
    EXPECT_EQ(errorOf(json::array({1, 2})), "s.json: result: expected a JSON object or null");
    EXPECT_EQ(errorOf({{"success", "yes"}}), "s.json: result: field 'success' must be true or false");
    EXPECT_EQ(errorOf({{"codes", {1, "two"}}}), "s.json: result: field 'codes' must hold only numbers");
    EXPECT_EQ(errorOf({{"voltages_v", 1.5}}), "s.json: result: field 'voltages_v' must be an array of numbers");
    EXPECT_EQ(errorOf({{"error", 42}}), "s.json: result: field 'error' must be a string");
    EXPECT_EQ(errorOf({{"limits", {{{"ring", 1}, {"limit_v", 2.0}}}}}),
              "s.json: result: limits[0]: missing field 'full_fsr_v'");
    EXPECT_EQ(errorOf({{"limits", "ring 1"}}), "s.json: result: field 'limits' must be an array");
}

TEST(SessionResult, ASessionWithAMalformedResultDoesNotOpen) {
    Session s;
    s.complete = true;
    s.result = {{"success", true}, {"codes", {1, 2}}};
    const std::string good = sessionToJson(s);
    EXPECT_EQ(sessionResult(sessionFromJson(good, "s.json")).codes, (std::vector<double>{1, 2}));

    json doc = json::parse(good);
    doc["result"]["codes"] = {1, nullptr};
    try {
        sessionFromJson(doc.dump(), "s.json");
        FAIL() << "a result with a null code opened";
    } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.what()), "s.json: result: field 'codes' must hold only numbers");
    }
}
