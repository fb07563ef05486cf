#pragma once
// A log file that cannot fill the disk: when the next line would take it past
// maxBytes, FILE becomes FILE.1 (FILE.1 becomes FILE.2, ... up to FILE.keep,
// the oldest dropped) and a new FILE starts. Lines are flushed as written, so
// a crash loses nothing before it. Not thread-safe: one writer, or a lock.
#include <cstdint>
#include <fstream>
#include <string>

namespace ringalign {

class RotatingLog {
public:
    // Appends to FILE if it is there. The directory must exist; InputError
    // naming the path if the file cannot be opened.
    explicit RotatingLog(std::string path, std::uintmax_t maxBytes = 1u << 20, int keep = 3);

    // Writes text and a newline. A failed write or rotation is not thrown:
    // logging never stops the program; failed() says it happened.
    void append(const std::string& text);
    bool failed() const { return failed_; }
    const std::string& path() const { return path_; }

private:
    void rotate();

    std::string path_;
    std::uintmax_t maxBytes_;
    int keep_;
    std::ofstream out_;
    std::uintmax_t size_ = 0;
    bool failed_ = false;
};

}  // namespace ringalign
