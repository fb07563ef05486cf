// The conventions of a command-line tool: --help and -h on every command (exit
// 0, standard output), usage on standard error and exit 2 for an unknown
// option or a missing value, and a man page that lists what --help lists.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "cli_run.hpp"

using ringalign::test::runRingalign;

namespace {

const char* const kCommands[] = {"spectrum", "design", "align", "study", "tables", "emulate", "ports", "hold", "apply", "calibrate"};

std::set<std::string> longOptions(const std::string& text) {
    std::set<std::string> found;
    const std::regex option(R"(--[a-z][a-z0-9-]*)");
    for (auto it = std::sregex_iterator(text.begin(), text.end(), option); it != std::sregex_iterator(); ++it)
        found.insert(it->str());
    return found;
}

// The man page with roff's escaped hyphens made plain again.
std::string plainManPage() {
    const auto r = runRingalign("--man");
    EXPECT_EQ(r.exitCode, 0);
    return std::regex_replace(r.out, std::regex(R"(\\-)"), "-");
}

}  // namespace

TEST(Help, EveryCommandAnswersHelpOnStandardOutput) {
    for (const std::string command : kCommands) {
        for (const char* flag : {"--help", "-h"}) {
            const auto r = runRingalign(command + " " + flag);
            EXPECT_EQ(r.exitCode, 0) << command << " " << flag;
            EXPECT_TRUE(r.err.empty()) << command << ": " << r.err;
            EXPECT_NE(r.out.find("Usage: ringalign " + command), std::string::npos) << r.out;
            EXPECT_NE(r.out.find("Exit codes"), std::string::npos) << command;
        }
    }
}

TEST(Help, AlignListsTheHardwareAndSessionOptions) {
    const auto r = runRingalign("align --help");
    ASSERT_EQ(r.exitCode, 0);
    for (const char* option : {"--board", "--laser", "--laser-model", "--watchdog-ms", "--session", "--voltage-limit",
                               "--target", "--sim", "--chip", "--seed", "--chip-file", "--noise-seed", "--method"})
        EXPECT_TRUE(longOptions(r.out).count(option)) << option;
    EXPECT_NE(r.out.find("=10000"), std::string::npos) << "the watchdog's default";
}

TEST(Help, TopLevelListsEveryCommandAndItsForms) {
    const auto r = runRingalign("--help");
    ASSERT_EQ(r.exitCode, 0);
    for (const std::string command : kCommands) EXPECT_NE(r.out.find("  " + command), std::string::npos) << command;
    EXPECT_NE(r.out.find("ringalign align --target NM --board PORT --laser PORT --laser-model M"), std::string::npos);
    EXPECT_NE(r.out.find("tables [--method fast|paper] [--repeats N]"), std::string::npos);
    EXPECT_NE(r.out.find("[--design D | --designs random [--rings 2-12]] [--target NM]"), std::string::npos);
    EXPECT_NE(r.out.find("--screenshot"), std::string::npos);
}

TEST(Help, UnknownOptionOrMissingValueGivesUsageOnStandardError) {
    const std::pair<std::string, std::string> cases[] = {
        {"align --target 1550 --sim --frobnicate", "unknown option --frobnicate"},
        {"align --sim --target", "--target"},
        {"study --trials", "--trials"},
        {"tables --repeats", "--repeats"},
        {"emulate --board /tmp/x", "--laser"},
        {"ports --bogus", "unknown option --bogus"},
    };
    for (const auto& [args, reason] : cases) {
        const auto r = runRingalign(args);
        EXPECT_EQ(r.exitCode, 2) << args;
        EXPECT_TRUE(r.out.empty()) << args << ": " << r.out;
        EXPECT_NE(r.err.find(reason), std::string::npos) << args << ": " << r.err;
        const std::string command = args.substr(0, args.find(' '));
        EXPECT_NE(r.err.find("Usage: ringalign " + command), std::string::npos) << args << ": " << r.err;
    }
}

TEST(Help, VersionAndUnknownCommand) {
    const auto v = runRingalign("--version");
    EXPECT_EQ(v.exitCode, 0);
    EXPECT_EQ(v.out.rfind("ringalign ", 0), 0u) << v.out;
    const auto bad = runRingalign("--no-such-option");
    EXPECT_EQ(bad.exitCode, 2);
    EXPECT_NE(bad.err.find("Usage: ringalign"), std::string::npos) << bad.err;
}

TEST(ManPage, ListsEveryOptionThatHelpLists) {
    const std::string man = plainManPage();
    ASSERT_NE(man.find(".TH RINGALIGN 1"), std::string::npos);
    for (const std::string command : kCommands) {
        EXPECT_NE(man.find(".SS " + command), std::string::npos) << command;
        for (const std::string& option : longOptions(runRingalign(command + " --help").out))
            EXPECT_NE(man.find(option), std::string::npos) << command << " " << option;
    }
    for (const std::string& option : longOptions(runRingalign("--help").out))
        EXPECT_NE(man.find(option), std::string::npos) << option;
}

TEST(ManPage, TheBuiltPageIsTheBinarysOwn) {
    // The build writes ringalign.1 beside the binary from `ringalign --man`.
    const std::string binary = RINGALIGN_BINARY;
    std::ifstream built(binary.substr(0, binary.rfind('/')) + "/ringalign.1");
    ASSERT_TRUE(built.good());
    std::stringstream text;
    text << built.rdbuf();
    EXPECT_EQ(text.str(), runRingalign("--man").out);
}
