#include "session_hdf5.hpp"

#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <utility>
#include <vector>

#include "alignment_run.hpp"  // FileError
#include "metrics.hpp"

namespace ringalign {

namespace {

using nlohmann::json;

// The innermost message on HDF5's error stack ("unable to open file", ...).
std::string hdf5Reason() {
    std::string reason;
    H5Ewalk2(
        H5E_DEFAULT, H5E_WALK_UPWARD,
        [](unsigned, const H5E_error2_t* e, void* out) -> herr_t {
            auto& text = *static_cast<std::string*>(out);
            if (text.empty() && e->desc) text = e->desc;
            return 0;
        },
        &reason);
    return reason.empty() ? "unknown HDF5 error" : reason;
}

// One HDF5 identifier, closed when it goes out of scope.
class Handle {
public:
    Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
    ~Handle() {
        if (id_ >= 0) close_(id_);
    }
    Handle(Handle&& other) noexcept : id_(other.release()), close_(other.close_) {}
    Handle(const Handle&) = delete;
    Handle& operator=(const Handle&) = delete;
    Handle& operator=(Handle&&) = delete;
    hid_t id() const { return id_; }
    hid_t release() { return std::exchange(id_, -1); }

private:
    hid_t id_;
    herr_t (*close_)(hid_t);
};

// Writes into one open file; every failed call throws FileError naming the path, the object and HDF5's reason.
class Hdf5Writer {
public:
    explicit Hdf5Writer(std::string path) : path_(std::move(path)) {}

    // For identifiers and for status codes (herr_t): negative is failure.
    hid_t check(hid_t id, const std::string& what) const {
        if (id < 0) throw FileError(path_ + ": cannot write HDF5 (" + what + "): " + hdf5Reason());
        return id;
    }

    Handle stringType(size_t size) const {
        Handle type(check(H5Tcopy(H5T_C_S1), "string type"), H5Tclose);
        check(H5Tset_size(type.id(), size), "string type");
        check(H5Tset_cset(type.id(), H5T_CSET_UTF8), "string type");
        return type;
    }

    void stringAttribute(hid_t object, const std::string& name, const std::string& value) const {
        Handle type = stringType(H5T_VARIABLE);
        Handle space(check(H5Screate(H5S_SCALAR), name), H5Sclose);
        Handle attr(check(H5Acreate2(object, name.c_str(), type.id(), space.id(), H5P_DEFAULT, H5P_DEFAULT), name),
                    H5Aclose);
        const char* text = value.c_str();
        check(H5Awrite(attr.id(), type.id(), &text), name);
    }

    template <class T>
    void numberAttribute(hid_t object, const std::string& name, hid_t type, T value) const {
        Handle space(check(H5Screate(H5S_SCALAR), name), H5Sclose);
        Handle attr(check(H5Acreate2(object, name.c_str(), type, space.id(), H5P_DEFAULT, H5P_DEFAULT), name),
                    H5Aclose);
        check(H5Awrite(attr.id(), type, &value), name);
    }

    // A JSON value as the attribute a reader expects: strings as text, numbers as
    // doubles (null as NaN), booleans as 0/1, anything else as its JSON text.
    void jsonAttribute(hid_t object, const std::string& name, const json& value, bool nullIsNumber) const {
        if (value.is_string())
            stringAttribute(object, name, value.get<std::string>());
        else if (value.is_boolean())
            numberAttribute<int>(object, name, H5T_NATIVE_INT, value.get<bool>() ? 1 : 0);
        else if (value.is_number_integer())
            numberAttribute<long long>(object, name, H5T_NATIVE_LLONG, value.get<long long>());
        else if (value.is_number())
            numberAttribute<double>(object, name, H5T_NATIVE_DOUBLE, value.get<double>());
        else if (value.is_null() && nullIsNumber)
            numberAttribute<double>(object, name, H5T_NATIVE_DOUBLE, std::numeric_limits<double>::quiet_NaN());
        else
            stringAttribute(object, name, value.dump());
    }

    void doubles(hid_t group, const char* name, const std::vector<double>& values, const char* unit) const {
        const hsize_t n = values.size();
        Handle space(check(H5Screate_simple(1, &n, nullptr), name), H5Sclose);
        Handle set(check(H5Dcreate2(group, name, H5T_NATIVE_DOUBLE, space.id(), H5P_DEFAULT, H5P_DEFAULT,
                                    H5P_DEFAULT),
                         name),
                   H5Dclose);
        if (n > 0) check(H5Dwrite(set.id(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), name);
        stringAttribute(set.id(), "unit", unit);
    }

    void spectrum(hid_t file, const char* name, const Spectrum& s) const {
        Handle group(check(H5Gcreate2(file, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), name), H5Gclose);
        doubles(group.id(), "wavelength_nm", s.wavelengthNm, "nm");
        doubles(group.id(), "drop_db", s.dropDb, "dB");
        doubles(group.id(), "thru_db", s.thruDb, "dB");
    }

    // One compound row per read, packed: stage, time_s, drop, thru, codes[rings].
    void reads(hid_t file, const Session& s) const {
        size_t stageChars = 1, rings = 0;
        for (const SessionRead& r : s.reads) {
            stageChars = std::max(stageChars, r.stage.size());
            rings = std::max(rings, r.codes.size());
        }
        const size_t timeAt = stageChars, dropAt = timeAt + 8, thruAt = dropAt + 8, codesAt = thruAt + 8;
        const size_t rowBytes = codesAt + 8 * rings;

        Handle row(check(H5Tcreate(H5T_COMPOUND, rowBytes), "reads type"), H5Tclose);
        Handle stage = stringType(stageChars);
        check(H5Tset_strpad(stage.id(), H5T_STR_NULLPAD), "reads type");
        check(H5Tinsert(row.id(), "stage", 0, stage.id()), "reads type");
        check(H5Tinsert(row.id(), "time_s", timeAt, H5T_NATIVE_DOUBLE), "reads type");
        check(H5Tinsert(row.id(), "drop", dropAt, H5T_NATIVE_DOUBLE), "reads type");
        check(H5Tinsert(row.id(), "thru", thruAt, H5T_NATIVE_DOUBLE), "reads type");
        if (rings > 0) {
            const hsize_t dims = rings;
            Handle codes(check(H5Tarray_create2(H5T_NATIVE_DOUBLE, 1, &dims), "reads type"), H5Tclose);
            check(H5Tinsert(row.id(), "codes", codesAt, codes.id()), "reads type");
        }

        std::vector<unsigned char> rows(rowBytes * s.reads.size());
        const double nan = std::numeric_limits<double>::quiet_NaN();
        for (size_t i = 0; i < s.reads.size(); ++i) {
            const SessionRead& r = s.reads[i];
            unsigned char* at = rows.data() + i * rowBytes;
            std::memcpy(at, r.stage.data(), r.stage.size());
            std::memcpy(at + timeAt, &r.timeS, 8);
            std::memcpy(at + dropAt, &r.reading.drop, 8);
            std::memcpy(at + thruAt, &r.reading.thru, 8);
            for (size_t k = 0; k < rings; ++k)  // a read with fewer codes (never, in practice) is padded with NaN
                std::memcpy(at + codesAt + 8 * k, k < r.codes.size() ? &r.codes[k] : &nan, 8);
        }
        const hsize_t n = s.reads.size();
        Handle space(check(H5Screate_simple(1, &n, nullptr), "reads"), H5Sclose);
        Handle set(check(H5Dcreate2(file, "reads", row.id(), space.id(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                         "reads"),
                   H5Dclose);
        if (n > 0) check(H5Dwrite(set.id(), row.id(), H5S_ALL, H5S_ALL, H5P_DEFAULT, rows.data()), "reads");
        stringAttribute(set.id(), "drop_unit", s.dropUnit);
        stringAttribute(set.id(), "thru_unit", s.thruUnit);
    }

    void session(hid_t file, const Session& s) const {
        for (const auto& [key, value] : sessionMetadata(s)) jsonAttribute(file, key, value, key == "target_nm");
        numberAttribute<int>(file, "schema_version", H5T_NATIVE_INT, s.schemaVersion);
        const std::pair<const char*, json> records[] = {
            {"parameters", s.parameters},
            {"result", s.result},
            {"chip", s.chip},
            {"metrics_before", metricsJson(s.metricsBefore)},
            {"metrics_after", metricsJson(s.metricsAfter)},
        };
        for (const auto& [key, value] : records) stringAttribute(file, key, value.dump());
        reads(file, s);
        spectrum(file, "spectrum_before", s.spectrumBefore);
        spectrum(file, "spectrum_after", s.spectrumAfter);
    }

private:
    std::string path_;
};

// HDF5 prints its error stack to stderr by default; the errors are reported as exceptions instead.
class QuietHdf5Errors {
public:
    QuietHdf5Errors() {
        H5Eget_auto2(H5E_DEFAULT, &function_, &data_);
        H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    }
    ~QuietHdf5Errors() { H5Eset_auto2(H5E_DEFAULT, function_, data_); }

private:
    H5E_auto2_t function_ = nullptr;
    void* data_ = nullptr;
};

}  // namespace

void writeSessionHdf5(const Session& session, const std::string& path) {
    const QuietHdf5Errors quiet;
    const std::string tmp = path + ".tmp." + std::to_string(::getpid());
    const Hdf5Writer writer(path);
    try {
        Handle file(writer.check(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), "create"),
                    H5Fclose);
        writer.session(file.id(), session);
        writer.check(H5Fclose(file.release()), "close");
    } catch (...) {
        std::remove(tmp.c_str());
        throw;
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        const std::string reason = std::strerror(errno);
        std::remove(tmp.c_str());
        throw FileError(path + ": cannot write HDF5: " + reason);
    }
}

}  // namespace ringalign
