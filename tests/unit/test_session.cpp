// Sessions: round trip, atomic save, journal recovery after a crash or a cut, bad files.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <fstream>
#include <random>
#include <sstream>

#include "chip.hpp"
#include "error.hpp"
#include "session.hpp"

using namespace ringalign;
namespace fs = std::filesystem;

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

// A fresh directory per test, removed afterwards.
class TempDir {
public:
    TempDir() {
        std::string pattern = (fs::temp_directory_path() / "ringalign-session-XXXXXX").string();
        if (!::mkdtemp(pattern.data())) throw std::runtime_error("mkdtemp failed");
        path_ = pattern;
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path_, ec);
    }
    std::string file(const std::string& name) const { return (path_ / name).string(); }
    const fs::path& path() const { return path_; }

private:
    fs::path path_;
};

std::string readFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

void writeFile(const std::string& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << text;
}

bool same(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

void expectSameVector(const std::vector<double>& a, const std::vector<double>& b, const char* what) {
    ASSERT_EQ(a.size(), b.size()) << what;
    for (size_t i = 0; i < a.size(); ++i) ASSERT_TRUE(same(a[i], b[i])) << what << "[" << i << "]: " << a[i] << " vs " << b[i];
}

void expectSameSpectrum(const Spectrum& a, const Spectrum& b, const char* what) {
    expectSameVector(a.wavelengthNm, b.wavelengthNm, what);
    expectSameVector(a.dropDb, b.dropDb, what);
    expectSameVector(a.thruDb, b.thruDb, what);
}

void expectSameMetrics(const PassbandMetrics& a, const PassbandMetrics& b, const char* what) {
    EXPECT_TRUE(same(a.centerNm, b.centerNm)) << what;
    EXPECT_TRUE(same(a.insertionLossDb, b.insertionLossDb)) << what;
    EXPECT_TRUE(same(a.fsrNm, b.fsrNm)) << what;
    EXPECT_TRUE(same(a.bw1dbNm, b.bw1dbNm)) << what;
    EXPECT_TRUE(same(a.bw3dbNm, b.bw3dbNm)) << what;
    EXPECT_TRUE(same(a.rippleDb, b.rippleDb)) << what;
    EXPECT_TRUE(same(a.thruExtinctionDb, b.thruExtinctionDb)) << what;
}

void expectSameReads(const std::vector<SessionRead>& a, const std::vector<SessionRead>& b) {
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) {
        ASSERT_EQ(a[i].stage, b[i].stage) << "read " << i;
        ASSERT_TRUE(same(a[i].timeS, b[i].timeS)) << "read " << i;
        ASSERT_TRUE(same(a[i].reading.drop, b[i].reading.drop)) << "read " << i;
        ASSERT_TRUE(same(a[i].reading.thru, b[i].reading.thru)) << "read " << i;
        expectSameVector(a[i].codes, b[i].codes, "codes");
    }
}

// Everything but `complete` (which the journal and finish() decide).
void expectSameSession(const Session& a, const Session& b) {
    EXPECT_EQ(a.schemaVersion, b.schemaVersion);
    EXPECT_EQ(a.createdUtc, b.createdUtc);
    EXPECT_EQ(a.station, b.station);
    EXPECT_EQ(a.labels.sampleId, b.labels.sampleId);
    EXPECT_EQ(a.labels.operatorName, b.labels.operatorName);
    EXPECT_EQ(a.labels.notes, b.labels.notes);
    EXPECT_EQ(a.softwareVersion, b.softwareVersion);
    EXPECT_EQ(a.boardFirmware, b.boardFirmware);
    EXPECT_EQ(a.laserIdn, b.laserIdn);
    EXPECT_EQ(a.dropUnit, b.dropUnit);
    EXPECT_EQ(a.thruUnit, b.thruUnit);
    EXPECT_EQ(a.profile, b.profile);
    EXPECT_EQ(a.calibration, b.calibration);
    EXPECT_EQ(a.method, b.method);
    EXPECT_TRUE(same(a.targetNm, b.targetNm)) << a.targetNm << " vs " << b.targetNm;
    EXPECT_EQ(a.chip, b.chip);
    EXPECT_EQ(a.parameters, b.parameters);
    EXPECT_EQ(a.result, b.result);
    expectSameReads(a.reads, b.reads);
    expectSameSpectrum(a.spectrumBefore, b.spectrumBefore, "spectrum before");
    expectSameSpectrum(a.spectrumAfter, b.spectrumAfter, "spectrum after");
    expectSameMetrics(a.metricsBefore, b.metricsBefore, "metrics before");
    expectSameMetrics(a.metricsAfter, b.metricsAfter, "metrics after");
}

// Reads like a run's: stages in order, integer codes, noisy readings, awkward doubles.
std::vector<SessionRead> makeReads(int count, int rings, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0, 1);
    std::uniform_int_distribution<int> code(0, 255);
    const char* stages[] = {"through-pass", "coordinate-descent", "nelder-mead", "polish"};
    std::vector<SessionRead> reads(count);
    for (int i = 0; i < count; ++i) {
        SessionRead& r = reads[i];
        r.stage = stages[std::min(3, i * 4 / std::max(count, 1))];
        for (int k = 0; k < rings; ++k) r.codes.push_back(code(rng));
        r.reading.drop = u(rng) * 3.3;
        r.reading.thru = u(rng) * 1e-7;  // tiny numbers keep every digit too
        r.timeS = i * 0.0123456789 + u(rng) * 1e-6;
    }
    return reads;
}

Session makeSession(int readCount) {
    Session s;
    s.createdUtc = "2026-12-13T07:10:26Z";
    s.station = "simulator: die C (\"quoted\", unicode \xce\xbb)";
    s.method = "paper";
    s.targetNm = 1550.6;
    s.labels = {"wafer 7, die B3", "A. N. Engineer", "second cool-down;\nfibre re-aligned \"by hand\""};
    s.softwareVersion = "0.1.0";
    s.boardFirmware = "ringalign-due 1.0";
    s.laserIdn = "SANTEC,TSL-570,12345678,1.2";
    s.dropUnit = "V";
    s.thruUnit = "mV";  // a unit of its own survives
    s.profile = {{"name", "bench 2"}, {"laser_power_mw", 2.0}};
    s.calibration = detectorToJson(DetectorChain{});
    s.chip = nlohmann::json::parse(R"({"kappa":[0.7071,0.2646,0.2,0.2,0.2646,0.7071],"ring_length_um":263.5,
        "neff":2.524,"ng":3.671,"lambda0_nm":1550.0,"loss_db_per_cm":20.0,"phase_offset_rad":[0.1,-2.9,3.1,0.0,1.5],
        "v2pi_v":[2.6,2.7,2.5,2.65,2.55],"crosstalk":[[1,0.05,0,0,0],[0.05,1,0.05,0,0],[0,0.05,1,0.05,0],
        [0,0,0.05,1,0.05],[0,0,0,0.05,1]],"dac_bits":8,"v_max":3.0})");
    s.parameters = {{"cd_cycles", 10}, {"nm_iterations", 400}, {"mode", "hardware"}};
    s.result = {{"success", true},        {"reads", readCount},   {"seconds", 1.25},
                {"codes", {12, 200, 37, 0, 255}}, {"voltages_v", {0.141, 2.353, 0.435, 0.0, 3.0}},
                {"phase_error_rad", 0.0123}, {"error", ""},        {"aborted", false}};
    s.reads = makeReads(readCount, 5, 7);
    if (!s.reads.empty()) s.reads.front().reading.thru = kNaN;  // a reading the station could not give
    if (s.reads.size() > 1) s.reads[1].codes = {0.1234567890123, 254.5, 1e-300, 3.0, 7e15 + 0.5};  // ideal mode: continuous
    for (int i = 0; i < 101; ++i) {
        s.spectrumBefore.wavelengthNm.push_back(1549.0 + i * 0.03);
        s.spectrumBefore.dropDb.push_back(-40.0 + std::sin(i * 0.1) * 7.123456789012345);
        s.spectrumBefore.thruDb.push_back(-0.5 - std::cos(i * 0.2));
    }
    // spectrumAfter empty; metricsBefore all unknown (NaN); metricsAfter partly known
    s.metricsAfter.centerNm = 1550.6012345678901;
    s.metricsAfter.insertionLossDb = -5.36;
    s.metricsAfter.bw1dbNm = 0.174;
    s.metricsAfter.bw3dbNm = 0.248;
    s.metricsAfter.rippleDb = 0.0;
    s.complete = true;
    return s;
}

std::vector<size_t> lineStarts(const std::string& text) {
    std::vector<size_t> starts{0};
    for (size_t i = 0; i < text.size(); ++i)
        if (text[i] == '\n' && i + 1 < text.size()) starts.push_back(i + 1);
    return starts;
}

std::string errorOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const InputError& e) {
        return e.what();
    }
    return "(no InputError)";
}

}  // namespace

TEST(Session, RoundTripKeepsEveryField) {
    const Session original = makeSession(300);
    const Session back = sessionFromJson(sessionToJson(original), "memory");
    expectSameSession(original, back);
    EXPECT_TRUE(back.complete);
    EXPECT_TRUE(std::isnan(back.metricsBefore.centerNm));
    EXPECT_TRUE(std::isnan(back.metricsAfter.fsrNm));
    EXPECT_TRUE(back.spectrumAfter.empty());
    EXPECT_TRUE(std::isnan(back.reads.front().reading.thru));

    Session incomplete = original;
    incomplete.complete = false;
    EXPECT_FALSE(sessionFromJson(sessionToJson(incomplete), "memory").complete);
}

TEST(Session, EmptySessionRoundTrips) {
    Session empty;  // NaN target, null JSON fields, no reads, no spectra
    const Session back = sessionFromJson(sessionToJson(empty), "memory");
    expectSameSession(empty, back);
    EXPECT_TRUE(std::isnan(back.targetNm));
    EXPECT_TRUE(back.chip.is_null());
    EXPECT_TRUE(back.reads.empty());
}

TEST(Session, SaveAndLoadFile) {
    TempDir dir;
    const std::string path = dir.file("run.session.json");
    const Session original = makeSession(1000);
    saveSession(original, path);
    expectSameSession(original, loadSession(path));
    // saving again replaces the file and leaves no temporary behind
    Session second = makeSession(10);
    second.method = "fast";
    saveSession(second, path);
    EXPECT_EQ(loadSession(path).method, "fast");
    EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
}

TEST(Session, PaperRunSizedSessionStaysCompact) {
    // The paper's method takes about 13,000 reads: the file must stay small enough
    // to save and load in well under a second (timed in bench_session). A read is
    // its numbers (four full-precision doubles, five codes) and separators, no keys.
    TempDir dir;
    const std::string path = dir.file("paper.json");
    Session s = makeSession(13000);
    saveSession(s, path);
    const auto bytes = fs::file_size(path);
    EXPECT_LT(bytes, 13000u * 110u) << "bytes per read: " << bytes / 13000.0;
    expectSameReads(s.reads, loadSession(path).reads);
}

TEST(Session, FailedSaveLeavesOldFileIntact) {
    TempDir dir;
    const std::string path = dir.file("run.json");
    const Session old = makeSession(5);
    saveSession(old, path);
    const std::string oldText = readFile(path);

    // A real write failure: the process may not write files past 4 KiB (EFBIG),
    // while the new session needs far more.
    struct rlimit saved;
    ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &saved), 0);
    struct sigaction ignore {}, previous {};
    ignore.sa_handler = SIG_IGN;
    ASSERT_EQ(::sigaction(SIGXFSZ, &ignore, &previous), 0);
    struct rlimit small = saved;
    small.rlim_cur = 4096;
    ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
    const std::string error = errorOf([&] { saveSession(makeSession(2000), path); });
    ::setrlimit(RLIMIT_FSIZE, &saved);
    ::sigaction(SIGXFSZ, &previous, nullptr);

    EXPECT_NE(error.find(path), std::string::npos) << error;
    EXPECT_NE(error.find("write failed"), std::string::npos) << error;
    EXPECT_EQ(readFile(path), oldText);
    expectSameSession(old, loadSession(path));
    EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1)
        << "the temporary file was not removed";
}

TEST(Session, SaveOntoDirectoryOrMissingDirectoryFails) {
    TempDir dir;
    fs::create_directory(dir.file("taken"));
    writeFile(dir.file("taken/keep.txt"), "keep");
    const std::string onDir = errorOf([&] { saveSession(makeSession(3), dir.file("taken")); });
    EXPECT_NE(onDir.find("is a directory"), std::string::npos) << onDir;
    EXPECT_EQ(readFile(dir.file("taken/keep.txt")), "keep");

    const std::string missing = errorOf([&] { saveSession(makeSession(3), dir.file("no/such/dir/run.json")); });
    EXPECT_NE(missing.find("no/such/dir/run.json"), std::string::npos) << missing;
    EXPECT_NE(missing.find("No such file"), std::string::npos) << missing;
}

TEST(SessionJournal, JournalsAndFinishes) {
    TempDir dir;
    const std::string path = dir.file("run.json");
    Session full = makeSession(50);
    Session header = full;
    header.reads.clear();
    header.result = nullptr;
    header.complete = false;

    SessionJournal journal(path, header);
    EXPECT_EQ(journal.journalPath(), journalPathFor(path));
    for (const SessionRead& r : full.reads) journal.append(r);

    // mid-run, the journal on disk already holds every read
    Session midRun = loadSession(journal.journalPath());
    EXPECT_FALSE(midRun.complete);
    expectSameReads(full.reads, midRun.reads);
    expectSameSpectrum(full.spectrumBefore, midRun.spectrumBefore, "spectrum before");
    EXPECT_EQ(midRun.chip, full.chip);
    EXPECT_TRUE(midRun.result.is_null());

    Session end = full;
    end.reads.clear();  // finish() uses the journal's reads
    end.complete = false;
    journal.finish(end);
    EXPECT_TRUE(journal.finished());
    EXPECT_FALSE(fs::exists(journal.journalPath()));
    const Session saved = loadSession(path);
    EXPECT_TRUE(saved.complete);
    expectSameSession(full, saved);
    EXPECT_THROW(journal.append(full.reads[0]), std::logic_error);
}

TEST(SessionJournal, FailedFinishKeepsTheJournal) {
    TempDir dir;
    const std::string path = dir.file("run.json");
    fs::create_directory(path);  // the final path is taken by a directory
    Session header = makeSession(0);
    SessionJournal journal(path, header);
    const auto reads = makeReads(20, 5, 3);
    for (const SessionRead& r : reads) journal.append(r);
    EXPECT_THROW(journal.finish(header), InputError);
    EXPECT_FALSE(journal.finished());
    expectSameReads(reads, loadJournal(journal.journalPath()).reads);
}

TEST(SessionJournal, CrashedRunLeavesALoadableJournal) {
    TempDir dir;
    const std::string path = dir.file("crashed.json");
    const Session full = makeSession(200);
    Session header = full;
    header.reads.clear();
    // A real crash: a child process journals 150 reads and is killed mid-run.
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
        SessionJournal journal(path, header);
        for (int i = 0; i < 150; ++i) journal.append(full.reads[i]);
        ::kill(::getpid(), SIGKILL);
        ::_exit(0);  // not reached
    }
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);

    EXPECT_FALSE(fs::exists(path));
    // a new run with the same session file must not overwrite what the crash left
    const std::string refused = errorOf([&] { SessionJournal again(path, header); });
    EXPECT_NE(refused.find("a journal of an earlier run that was cut off is still there"), std::string::npos)
        << refused;
    const Session recovered = loadSession(journalPathFor(path));
    EXPECT_FALSE(recovered.complete);
    EXPECT_EQ(recovered.method, full.method);
    EXPECT_TRUE(same(recovered.targetNm, full.targetNm));
    expectSameReads(std::vector<SessionRead>(full.reads.begin(), full.reads.begin() + 150), recovered.reads);
    expectSameMetrics(recovered.metricsBefore, full.metricsBefore, "metrics before");
}

TEST(SessionJournal, LaterHeaderLinesRecordWhatWasLearntDuringTheRun) {
    TempDir dir;
    const std::string path = dir.file("run.json");
    const Session full = makeSession(10);
    Session header = full;
    header.reads.clear();
    header.spectrumBefore = {};  // measured after the journal was started
    header.result = nullptr;
    const std::string journalPath = journalPathFor(path);
    std::string beforeUpdate;
    {
        SessionJournal journal(path, header);
        for (int i = 0; i < 5; ++i) journal.append(full.reads[i]);
        beforeUpdate = readFile(journalPath);
        Session learnt = header;
        learnt.spectrumBefore = full.spectrumBefore;
        learnt.result = {{"aborted", false}};
        journal.updateHeader(learnt);
        for (int i = 5; i < 10; ++i) journal.append(full.reads[i]);
    }  // cut off before finish()
    const Session recovered = loadJournal(journalPath);
    expectSameReads(full.reads, recovered.reads);
    expectSameSpectrum(full.spectrumBefore, recovered.spectrumBefore, "spectrum before");
    EXPECT_EQ(recovered.result, (nlohmann::json{{"aborted", false}}));

    // cut inside the header update: the first header and the reads before it remain
    const std::string text = readFile(journalPath);
    writeFile(journalPath, text.substr(0, beforeUpdate.size() + 1000));
    const Session cut = loadJournal(journalPath);
    EXPECT_EQ(cut.reads.size(), 5u);
    EXPECT_TRUE(cut.spectrumBefore.empty());
    EXPECT_TRUE(cut.result.is_null());
}

TEST(SessionJournal, CutAtEveryByteOfItsLastLinesLoadsEveryWholeRead) {
    TempDir dir;
    const std::string path = dir.file("run.json");
    const auto reads = makeReads(12, 5, 11);
    Session header = makeSession(0);
    header.spectrumBefore = {};  // a short header keeps the ~300 loads below quick under ASan
    header.chip = nullptr;
    {
        SessionJournal journal(path, header);
        for (const SessionRead& r : reads) journal.append(r);
    }  // destroyed without finish(): the journal stays
    const std::string text = readFile(journalPathFor(path));
    const std::vector<size_t> starts = lineStarts(text);
    ASSERT_EQ(starts.size(), reads.size() + 1);  // header + one line per read

    const std::string cutPath = dir.file("cut.journal");
    const size_t firstCut = starts[starts.size() - 3];  // the last three read lines
    for (size_t cut = firstCut; cut <= text.size(); ++cut) {
        writeFile(cutPath, text.substr(0, cut));
        // a read counts once its closing bracket is on disk
        size_t whole = 0;
        for (size_t line = 1; line < starts.size(); ++line) {
            const size_t end = line + 1 < starts.size() ? starts[line + 1] - 1 : text.size() - 1;
            if (cut >= end) ++whole;  // end is the '\n'; [start, end) is the row
        }
        Session loaded;
        ASSERT_NO_THROW(loaded = loadJournal(cutPath)) << "cut at byte " << cut;
        ASSERT_EQ(loaded.reads.size(), whole) << "cut at byte " << cut;
        expectSameReads(std::vector<SessionRead>(reads.begin(), reads.begin() + whole), loaded.reads);
        EXPECT_FALSE(loaded.complete);
    }

    // Cut inside the header: nothing to recover, and the error says so.
    writeFile(cutPath, text.substr(0, starts[1] / 2));
    const std::string error = errorOf([&] { loadJournal(cutPath); });
    EXPECT_NE(error.find("header line is cut off"), std::string::npos) << error;
}

TEST(SessionJournal, MalformedLineIsNamedAndTheFileKept) {
    TempDir dir;
    const std::string path = dir.file("run.json");
    {
        SessionJournal journal(path, makeSession(0));
        for (const SessionRead& r : makeReads(10, 5, 5)) journal.append(r);
    }
    std::string text = readFile(journalPathFor(path));
    const auto starts = lineStarts(text);
    text.replace(starts[4], 1, "#");  // line 5 (the 4th read) no longer parses
    writeFile(journalPathFor(path), text);
    const std::string error = errorOf([&] { loadSession(journalPathFor(path)); });
    EXPECT_NE(error.find("line 5"), std::string::npos) << error;
    EXPECT_EQ(readFile(journalPathFor(path)), text);

    text = readFile(journalPathFor(path));
    text.replace(starts[4], starts[5] - starts[4], "[\"cd\",0.5,\"x\",1]\n");
    writeFile(journalPathFor(path), text);
    const std::string badField = errorOf([&] { loadJournal(journalPathFor(path)); });
    EXPECT_NE(badField.find("line 5: drop must be a number"), std::string::npos) << badField;
}

TEST(Session, SchemaVersionIsChecked) {
    Session s = makeSession(3);
    s.schemaVersion = kSessionSchemaVersion + 1;
    const std::string newer = errorOf([&] { sessionFromJson(sessionToJson(s), "new.json"); });
    EXPECT_NE(newer.find("new.json: schema_version " + std::to_string(kSessionSchemaVersion + 1) + " is newer"),
              std::string::npos)
        << newer;

    std::string text = sessionToJson(makeSession(3));
    const size_t at = text.find("  \"schema_version\"");
    text.erase(at, text.find('\n', at) + 1 - at);
    const std::string missing = errorOf([&] { sessionFromJson(text, "old.json"); });
    EXPECT_NE(missing.find("old.json: missing field 'schema_version'"), std::string::npos) << missing;

    s.schemaVersion = 0;
    EXPECT_NE(errorOf([&] { sessionFromJson(sessionToJson(s), "x"); }).find("invalid schema_version 0"),
              std::string::npos);

    // a journal written by a newer RingAlign is refused too
    TempDir dir;
    s.schemaVersion = kSessionSchemaVersion + 1;
    { SessionJournal journal(dir.file("j.json"), s); }
    const std::string journalError = errorOf([&] { loadJournal(journalPathFor(dir.file("j.json"))); });
    EXPECT_NE(journalError.find("line 1: schema_version"), std::string::npos) << journalError;
}

TEST(Session, GarbageFilesGiveClearErrors) {
    TempDir dir;
    const std::string path = dir.file("garbage.json");
    std::string bytes(4096, '\0');
    std::mt19937 rng(9);
    for (char& c : bytes) c = static_cast<char>(rng());
    writeFile(path, bytes);
    EXPECT_NE(errorOf([&] { loadSession(path); }).find(path + ": not valid JSON"), std::string::npos);
    EXPECT_NE(errorOf([&] { loadJournal(path); }).find("not a RingAlign journal"), std::string::npos);

    writeFile(path, "");
    EXPECT_NE(errorOf([&] { loadSession(path); }).find("empty file"), std::string::npos);

    writeFile(path, R"({"kappa": [0.5, 0.5], "ring_length_um": 100})");  // a chip file, not a session
    EXPECT_NE(errorOf([&] { loadSession(path); }).find("not a RingAlign session"), std::string::npos);
    writeFile(path, "[1, 2, 3]");
    EXPECT_NE(errorOf([&] { loadSession(path); }).find("not a RingAlign session"), std::string::npos);

    EXPECT_NE(errorOf([&] { loadSession(dir.file("missing.json")); }).find("cannot open file"), std::string::npos);
    EXPECT_NE(errorOf([&] { loadSession(dir.path().string()); }).find("is a directory"), std::string::npos);

    // malformed fields are named
    std::string text = sessionToJson(makeSession(4));
    const auto replaced = [&](const std::string& from, const std::string& to) {
        std::string t = text;
        const size_t at = t.find(from);
        EXPECT_NE(at, std::string::npos) << from;
        return t.replace(at, from.size(), to);
    };
    EXPECT_NE(errorOf([&] { sessionFromJson(replaced("\"target_nm\": 1550.6", "\"target_nm\": \"x\""), "f"); })
                  .find("f: field 'target_nm' must be a number or null"),
              std::string::npos);
    EXPECT_NE(errorOf([&] { sessionFromJson(replaced("\"drop_db\":[", "\"drop_db\":[1,"), "f"); })
                  .find("f: spectrum_before: wavelength_nm, drop_db and thru_db must have the same length"),
              std::string::npos);
    EXPECT_NE(errorOf([&] { sessionFromJson(replaced("\"target_nm\": 1550.6", "\"target_nm\": 1e999"), "f"); })
                  .find("f: not valid JSON"),
              std::string::npos);  // a number too large for a double
    EXPECT_NE(errorOf([&] { sessionFromJson(replaced("\n    [0,", "\n    [9,"), "f"); })
                  .find("f: reads[0]: stage must be an index into read_stages"),
              std::string::npos);
    EXPECT_NE(errorOf([&] { sessionFromJson(replaced("\"complete\": true", "\"complete\": 1"), "f"); })
                  .find("field 'complete' must be true or false"),
              std::string::npos);
}

TEST(Session, RecoversTheSimulatedChipFromASavedSessionAndAJournal) {
    TempDir dir;
    const ChipSpec die = demoDie("C");
    Session s = makeSession(20);
    s.chip = nlohmann::json::parse(chipToJson(die));
    const std::string path = dir.file("die-c.json");
    saveSession(s, path);
    { SessionJournal journal(dir.file("die-c-run.json"), s); }  // cut off before finish()
    const std::vector<double> codes = {12, 200, 37, 0, 255};
    const SimulatedChip original(die);
    for (const std::string& file : {path, journalPathFor(dir.file("die-c-run.json"))}) {
        const ChipSpec recovered = chipFromJson(loadSession(file).chip.dump(), file);
        EXPECT_EQ(chipToJson(recovered), chipToJson(die)) << file;
        const SimulatedChip chip(recovered);
        EXPECT_EQ(chip.phaseErrorRad(1550.6, codes), original.phaseErrorRad(1550.6, codes)) << file;
        EXPECT_EQ(chip.idealReading(1550.6, codes).drop, original.idealReading(1550.6, codes).drop) << file;
    }
}

TEST(Session, DamagedFilesOnlyEverGiveInputError) {
    // Flipped, dropped and inserted bytes anywhere in a session file or a journal:
    // every load either succeeds or throws InputError (nothing else, no crash).
    TempDir dir;
    Session small = makeSession(6);
    small.spectrumBefore = {};
    small.chip = nullptr;
    std::string journalText;
    {
        SessionJournal journal(dir.file("j.json"), small);  // the header, then the 6 reads
        journalText = readFile(journal.journalPath());
    }
    std::mt19937_64 rng(123);
    const char alphabet[] = "{}[],:\"0123456789-.eEnul tfrsa\n\\";
    int failures = 0, successes = 0;
    for (const std::string& original : {sessionToJson(small), journalText}) {
        for (int trial = 0; trial < 600; ++trial) {
            std::string text = original;
            const int edits = 1 + static_cast<int>(rng() % 3);
            for (int e = 0; e < edits && !text.empty(); ++e) {
                const size_t at = rng() % text.size();
                const char c = alphabet[rng() % (sizeof alphabet - 1)];
                switch (rng() % 3) {
                    case 0: text[at] = c; break;
                    case 1: text.erase(at, 1 + rng() % 8); break;
                    default: text.insert(at, 1, c); break;
                }
            }
            try {
                sessionFromJson(text, "damaged");
                ++successes;
            } catch (const InputError&) {
                ++failures;
            } catch (const std::exception& e) {
                FAIL() << "not an InputError: " << e.what() << "\n" << text;
            }
        }
    }
    EXPECT_GT(failures, 0);
    EXPECT_GT(successes, 0);
}

TEST(Session, MetricsFromJsonInvertsMetricsJson) {
    PassbandMetrics m;
    m.centerNm = 1550.24;
    m.bw3dbNm = 0.248;
    m.thruExtinctionDb = 21.5;
    const PassbandMetrics back = metricsFromJson(metricsJson(m), "metrics");
    expectSameMetrics(m, back, "metrics");
    EXPECT_THROW(metricsFromJson(nlohmann::json{{"fsr_nm", "wide"}}, "metrics"), InputError);
}

TEST(Session, UtcTimestampIsIso8601) {
    const std::string t = utcTimestampNow();
    ASSERT_EQ(t.size(), 20u) << t;
    EXPECT_EQ(t[4], '-');
    EXPECT_EQ(t[10], 'T');
    EXPECT_EQ(t.back(), 'Z');
    EXPECT_GE(std::stoi(t.substr(0, 4)), 2024);
}

TEST(Session, MetadataGoesFirstInTheFileAndRoundTripsThroughAJournal) {
    TempDir dir;
    const Session original = makeSession(20);
    const std::string text = sessionToJson(original);
    // what was measured is near the top, for a person reading the file
    EXPECT_LT(text.find("\"sample_id\": \"wafer 7, die B3\""), text.find("\"reads\""));
    EXPECT_NE(text.find("\"drop_unit\": \"V\""), std::string::npos);
    const std::string path = dir.file("s.json");
    {
        SessionJournal journal(path, original);  // the header line holds the metadata, the reads follow
        const Session fromJournal = loadJournal(journalPathFor(path));
        expectSameSession(original, fromJournal);
    }
}

// A session written by RingAlign 0.1.0 at commit 004561c, before sessions
// recorded sample, operator, versions and units (align --sim --chip B
// --target 1550.6 --method fast, 61-point spectra): it still opens, with the
// unit every station of that version read in.
TEST(Session, SessionFromBeforeTheMetadataStillOpens) {
    const Session s = loadSession(std::string(RINGALIGN_SOURCE_DIR) + "/tests/data/session-0.1.0-before-metadata.json");
    EXPECT_TRUE(s.complete);
    EXPECT_EQ(s.station, "simulated chip B");
    EXPECT_EQ(s.method, "fast");
    EXPECT_EQ(s.reads.size(), 993u);
    EXPECT_EQ(s.spectrumAfter.size(), 61u);
    EXPECT_NEAR(s.metricsAfter.centerNm, 1550.6, 0.05);
    EXPECT_EQ(s.labels.sampleId, "");
    EXPECT_EQ(s.softwareVersion, "");
    EXPECT_EQ(s.dropUnit, "V");
    EXPECT_EQ(s.thruUnit, "V");
    EXPECT_TRUE(s.profile.is_null());
    EXPECT_TRUE(s.calibration.is_null());
    // and saving it again writes the new fields without losing a read
    const Session again = sessionFromJson(sessionToJson(s), "memory");
    expectSameSession(s, again);
}

TEST(Session, MetadataFieldsOfTheWrongTypeAreNamed) {
    std::string text = sessionToJson(makeSession(2));
    const std::string good = "\"operator\": \"A. N. Engineer\"";
    text.replace(text.find(good), good.size(), "\"operator\": 7");
    EXPECT_NE(errorOf([&] { sessionFromJson(text, "s.json"); }).find("field 'operator' must be a string"),
              std::string::npos);
    text = sessionToJson(makeSession(2));
    const size_t at = text.find("\"profile\": ");
    text.replace(at, text.find('\n', at) - at, "\"profile\": [1, 2],");
    EXPECT_NE(errorOf([&] { sessionFromJson(text, "s.json"); }).find("field 'profile' must be an object or null"),
              std::string::npos);
}

TEST(Session, CsvExportCarriesTheMetadataAsCommentLines) {
    TempDir dir;
    Session s = makeSession(5);
    s.spectrumAfter = s.spectrumBefore;
    for (double& d : s.spectrumAfter.dropDb) d += 10;
    const std::string path = dir.file("die B3.csv");
    const std::vector<std::string> written = exportSessionSpectraCsv(s, path);
    ASSERT_EQ(written.size(), 2u);
    EXPECT_EQ(written[1], dir.file("die B3-initial.csv"));

    const std::string text = readFile(path);
    EXPECT_EQ(text.rfind("# sample_id: \"wafer 7, die B3\"\n# operator: \"A. N. Engineer\"\n", 0), 0u) << text.substr(0, 200);
    EXPECT_NE(text.find("# notes: \"second cool-down;\\nfibre re-aligned \\\"by hand\\\"\"\n"), std::string::npos);
    EXPECT_NE(text.find("# target_nm: 1550.6\n"), std::string::npos);
    EXPECT_NE(text.find("# drop_unit: \"V\"\n# thru_unit: \"mV\"\n"), std::string::npos);
    EXPECT_NE(text.find("\nwavelength_nm,drop_db,thru_db\n"), std::string::npos);
    for (const std::string& line : {std::string("# calibration: "), std::string("# software_version: \"0.1.0\"")})
        EXPECT_NE(text.find(line), std::string::npos) << line;

    // the reader skips the comments and gets the numbers back (to the 6 decimals written)
    const Spectrum after = readSpectrumCsv(path), before = readSpectrumCsv(written[1]);
    ASSERT_EQ(after.size(), s.spectrumAfter.size());
    ASSERT_EQ(before.size(), s.spectrumBefore.size());
    for (size_t i = 0; i < after.size(); ++i) {
        EXPECT_NEAR(after.dropDb[i], s.spectrumAfter.dropDb[i], 1e-6);
        EXPECT_NEAR(before.dropDb[i], s.spectrumBefore.dropDb[i], 1e-6);
    }

    Session none = makeSession(0);
    none.spectrumBefore = {};
    EXPECT_NE(errorOf([&] { exportSessionSpectraCsv(none, dir.file("none.csv")); }).find("no spectrum"),
              std::string::npos);
    EXPECT_EQ(initialSpectrumCsvPath("/a.b/run"), "/a.b/run-initial.csv");
    EXPECT_EQ(initialSpectrumCsvPath("run.csv"), "run-initial.csv");
}
