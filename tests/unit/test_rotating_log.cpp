// The window's log file: appends, rotates at its size limit, keeps `keep` old files.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "error.hpp"
#include "rotating_log.hpp"

using namespace ringalign;
namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
    std::ifstream in(p);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

}  // namespace

TEST(RotatingLog, RotatesAtTheLimitAndKeepsTheNewestFiles) {
    const fs::path dir = fs::temp_directory_path() / ("ringalign-log-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    const std::string path = (dir / "ringalign.log").string();
    {
        RotatingLog log(path, 100, 2);
        for (int i = 0; i < 30; ++i) log.append("line " + std::to_string(i) + " xxxxxxxxxxxx");  // 20-21 bytes each
        EXPECT_FALSE(log.failed());
    }
    // the newest lines in the file, the ones before in .1 and .2, older ones gone
    const std::string now = slurp(path), one = slurp(path + ".1"), two = slurp(path + ".2");
    EXPECT_NE(now.find("line 29 "), std::string::npos);
    EXPECT_LE(fs::file_size(path), 100u);
    EXPECT_LE(fs::file_size(path + ".1"), 100u);
    EXPECT_FALSE(one.empty());
    EXPECT_FALSE(two.empty());
    EXPECT_FALSE(fs::exists(path + ".3"));
    EXPECT_EQ(now.find("line 0 "), std::string::npos);
    EXPECT_EQ((two + one + now).find("line 0 "), std::string::npos) << "the oldest lines were dropped";
    // in order across the files: .2 before .1 before the file
    const std::string all = two + one + now;
    EXPECT_LT(all.find("line 20 "), all.find("line 29 "));

    // reopening appends to the file, counting what it already holds
    {
        RotatingLog again(path, 100, 2);
        again.append("after reopen");
    }
    EXPECT_NE(slurp(path).find("after reopen"), std::string::npos);  // rotation comes before the line, never after
    EXPECT_THROW(RotatingLog((dir / "no-such-dir" / "x.log").string()), InputError);
    fs::remove_all(dir);
}
