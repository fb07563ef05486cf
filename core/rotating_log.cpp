#include "rotating_log.hpp"

#include <cstdio>
#include <filesystem>

#include "error.hpp"

namespace ringalign {

RotatingLog::RotatingLog(std::string path, std::uintmax_t maxBytes, int keep)
    : path_(std::move(path)), maxBytes_(maxBytes), keep_(keep < 1 ? 1 : keep) {
    out_.open(path_, std::ios::app | std::ios::binary);
    if (!out_) throw InputError(path_ + ": cannot open the log file");
    std::error_code ec;
    const std::uintmax_t existing = std::filesystem::file_size(path_, ec);
    size_ = ec ? 0 : existing;
}

void RotatingLog::append(const std::string& text) {
    const std::uintmax_t bytes = text.size() + 1;
    if (size_ > 0 && size_ + bytes > maxBytes_) rotate();
    if (!out_.is_open()) return;
    out_ << text << '\n';
    out_.flush();
    if (!out_) failed_ = true;
    size_ += bytes;
}

void RotatingLog::rotate() {
    out_.close();
    const auto numbered = [this](int k) { return path_ + "." + std::to_string(k); };
    std::remove(numbered(keep_).c_str());
    for (int k = keep_ - 1; k >= 1; --k) std::rename(numbered(k).c_str(), numbered(k + 1).c_str());
    if (std::rename(path_.c_str(), numbered(1).c_str()) != 0) failed_ = true;
    out_.open(path_, std::ios::trunc | std::ios::binary);
    if (!out_) failed_ = true;
    size_ = 0;
}

}  // namespace ringalign
