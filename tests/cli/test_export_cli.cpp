// What a session says was measured, from `ringalign align --sample-id ...` to
// `ringalign export`, run as the real binary.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "chip.hpp"
#include "cli_run.hpp"
#include "session.hpp"
#include "version.hpp"

using ringalign::test::runRingalign;
using ringalign::test::shellQuote;

namespace {

std::string readFile(const std::string& path) {
    std::ifstream in(path);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// A temporary file of this test process alone: ctest runs the tests of this
// file in parallel processes, which must not write each other's files.
std::string processTemp(const std::string& name) {
    return ::testing::TempDir() + "/" + std::to_string(::getpid()) + "." + name;
}

// One aligned session of demo die B with labels, written once per test process
// (ctest runs the tests below in parallel processes: each has its own file).
const std::string& labelledSession() {
    static const std::string path = [] {
        const std::string p = processTemp("cli_labelled_session.json");
        std::remove(p.c_str());
        const auto r = runRingalign("align --sim --chip B --target 1550.6 --session " + shellQuote(p) +
                                    " --sample-id 'wafer 7, die B3' --operator 'A. N. Engineer'"
                                    " --notes 'after the second cool-down'");
        EXPECT_EQ(r.exitCode, 0) << r.err << r.out;
        return p;
    }();
    return path;
}

}  // namespace

TEST(SessionRecord, AlignRecordsSampleOperatorNotesVersionUnitsAndCalibration) {
    const ringalign::Session s = ringalign::loadSession(labelledSession());
    EXPECT_EQ(s.labels.sampleId, "wafer 7, die B3");
    EXPECT_EQ(s.labels.operatorName, "A. N. Engineer");
    EXPECT_EQ(s.labels.notes, "after the second cool-down");
    EXPECT_EQ(s.softwareVersion, ringalign::softwareVersion());
    EXPECT_FALSE(s.softwareVersion.empty());
    EXPECT_EQ(s.dropUnit, "V");
    EXPECT_EQ(s.thruUnit, "V");
    EXPECT_EQ(s.boardFirmware, "");  // a simulator has no board
    // the calibration is the simulated die's own detector chain
    ASSERT_TRUE(s.calibration.is_object());
    const ringalign::DetectorChain chain =
        ringalign::detectorFromJson(s.calibration, ringalign::DetectorChain{}, "calibration");
    EXPECT_EQ(ringalign::detectorToJson(chain), ringalign::detectorToJson(ringalign::demoDie("B").detector));
}

TEST(ExportCommand, CsvCarriesTheMetadataAsCommentLines) {
    const std::string csv = processTemp("cli_export.csv");
    const auto r = runRingalign("export " + shellQuote(labelledSession()) + " --csv " + shellQuote(csv));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const std::string text = readFile(csv);
    EXPECT_EQ(text.rfind("# sample_id: \"wafer 7, die B3\"\n# operator: \"A. N. Engineer\"\n", 0), 0u)
        << text.substr(0, 300);
    EXPECT_NE(text.find("# drop_unit: \"V\"\n"), std::string::npos);
    const ringalign::Session s = ringalign::loadSession(labelledSession());
    EXPECT_EQ(ringalign::readSpectrumCsv(csv).size(), s.spectrumAfter.size());
    EXPECT_EQ(ringalign::readSpectrumCsv(ringalign::initialSpectrumCsvPath(csv)).size(), s.spectrumBefore.size());
    EXPECT_NE(r.out.find("wrote " + csv), std::string::npos) << r.out;
}

TEST(ExportCommand, ErrorsHaveTheirExitCodes) {
    auto r = runRingalign("export " + shellQuote(labelledSession()));
    EXPECT_EQ(r.exitCode, 2) << "nothing asked";
    EXPECT_NE(r.err.find("--csv"), std::string::npos) << r.err;
    r = runRingalign("export /nonexistent/s.json --csv /tmp/x.csv");
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_NE(r.err.find("/nonexistent/s.json"), std::string::npos) << r.err;
    r = runRingalign("export " + shellQuote(labelledSession()) + " --csv /nonexistent/dir/x.csv");
    EXPECT_EQ(r.exitCode, 3) << r.err;
    EXPECT_NE(r.err.find("/nonexistent/dir/x.csv"), std::string::npos) << r.err;
}

namespace {

// python3 check_session_hdf5.py H5 SESSION: h5py reads the file back and compares it with the session.
ringalign::test::CommandResult checkWithH5py(const std::string& h5, const std::string& session) {
    const std::string out = processTemp("cli_h5py.out");
    const std::string command = std::string(RINGALIGN_SYSTEM_PYTHON) + " " + shellQuote(std::string(RINGALIGN_SOURCE_DIR) + "/tests/cli/check_session_hdf5.py") +
                                " " + shellQuote(h5) + " " + shellQuote(session) + " >" + shellQuote(out) + " 2>&1";
    ringalign::test::CommandResult r;
    const int status = std::system(command.c_str());
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = readFile(out);
    return r;
}

}  // namespace

TEST(ExportCommand, Hdf5ReadsBackWithH5py) {
    const std::string h5 = processTemp("cli_export.h5");
    std::remove(h5.c_str());
    const auto r = runRingalign("export " + shellQuote(labelledSession()) + " --hdf5 " + shellQuote(h5));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    std::ifstream in(h5, std::ios::binary);
    char magic[8] = {};
    in.read(magic, 8);
    EXPECT_EQ(std::string(magic, 8), std::string("\x89HDF\r\n\x1a\n", 8));

    const auto check = checkWithH5py(h5, labelledSession());
    EXPECT_EQ(check.exitCode, 0) << check.out;
    EXPECT_NE(check.out.find("sample 'wafer 7, die B3'"), std::string::npos) << check.out;

    // the check can fail: the same file against another run's session
    const std::string other = processTemp("cli_other_session.json");
    std::remove(other.c_str());
    ASSERT_EQ(runRingalign("align --sim --chip B --target 1550.6 --noise-seed 2 --sample-id B3 --session " +
                           shellQuote(other))
                  .exitCode,
              0);
    const auto mismatch = checkWithH5py(h5, other);
    EXPECT_EQ(mismatch.exitCode, 1) << mismatch.out;
    EXPECT_NE(mismatch.out.find("sample_id"), std::string::npos) << mismatch.out;
}

TEST(ExportCommand, Hdf5OfAJournalAndOfAnUnwritablePath) {
    // a run cut off before its end: the journal exports with complete = 0 and every read it holds
    ringalign::Session s = ringalign::loadSession(labelledSession());
    const std::string journalOf = processTemp("cli_cut_session.json");
    std::remove(ringalign::journalPathFor(journalOf).c_str());
    {
        ringalign::Session header = s;
        header.reads.resize(10);
        header.spectrumAfter = {};
        ringalign::SessionJournal journal(journalOf, header);
    }
    const std::string h5 = processTemp("cli_cut.h5");
    const auto r = runRingalign("export " + shellQuote(ringalign::journalPathFor(journalOf)) + " --hdf5 " + shellQuote(h5));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    // compare with the journal as a session file says it (h5py's reader takes one JSON document)
    const std::string asFile = processTemp("cli_cut_as_file.json");
    std::ofstream(asFile) << ringalign::sessionToJson(ringalign::loadSession(ringalign::journalPathFor(journalOf)));
    const auto check = checkWithH5py(h5, asFile);
    EXPECT_EQ(check.exitCode, 0) << check.out;
    EXPECT_NE(check.out.find("10 reads, 3001 + 0 spectrum points"), std::string::npos) << check.out;

    const auto unwritable = runRingalign("export " + shellQuote(labelledSession()) + " --hdf5 /nonexistent/dir/x.h5");
    EXPECT_EQ(unwritable.exitCode, 3) << unwritable.err;
    EXPECT_NE(unwritable.err.find("/nonexistent/dir/x.h5"), std::string::npos) << unwritable.err;
    std::remove(ringalign::journalPathFor(journalOf).c_str());
}
