#include "calibration.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "error.hpp"
#include "json_fields.hpp"

namespace ringalign {

using nlohmann::json;

std::vector<double> Calibration::fullScalePhaseRad(double fullScaleV) const {
    std::vector<double> out;
    for (double v : v2piV) {
        const double r = fullScaleV / v;
        out.push_back(2.0 * M_PI * r * r);
    }
    return out;
}

double Calibration::medianCrosstalkOntoRingBefore() const {
    if (!hasCrosstalk() || ringCount() < 2) return std::numeric_limits<double>::quiet_NaN();
    std::vector<double> x;
    for (int k = 1; k < ringCount(); ++k) x.push_back(crosstalk(k - 1, k));
    std::sort(x.begin(), x.end());
    const size_t m = x.size() / 2;
    return x.size() % 2 ? x[m] : 0.5 * (x[m - 1] + x[m]);
}

Calibration Calibration::fromFullScalePhase(const std::vector<double>& fullScalePhaseRad, double fullScaleV) {
    Calibration c;
    for (double s : fullScalePhaseRad) c.v2piV.push_back(fullScaleV * std::sqrt(2.0 * M_PI / s));
    return c;
}

namespace {

json matrixJson(const Eigen::MatrixXd& m) {
    if (m.size() == 0) return nullptr;
    json rows = json::array();
    for (int i = 0; i < m.rows(); ++i) {
        json row = json::array();
        for (int j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
        rows.push_back(row);
    }
    return rows;
}

Eigen::MatrixXd matrixFrom(const json& v, int n, const std::string& field, const std::string& origin) {
    if (v.is_null()) return {};
    const std::string what = origin + ": field '" + field + "'";
    if (!v.is_array() || static_cast<int>(v.size()) != n)
        throw InputError(what + " must be null or " + std::to_string(n) + " rows");
    Eigen::MatrixXd m(n, n);
    for (int i = 0; i < n; ++i) {
        if (!v[i].is_array() || static_cast<int>(v[i].size()) != n)
            throw InputError(what + " row " + std::to_string(i) + " must hold " + std::to_string(n) + " numbers");
        for (int j = 0; j < n; ++j) {
            if (!v[i][j].is_number() || !std::isfinite(v[i][j].get<double>()))
                throw InputError(what + " must hold only numbers");
            m(i, j) = v[i][j].get<double>();
        }
    }
    return m;
}

}  // namespace

const char* v2piBasisName(V2piBasis basis) {
    switch (basis) {
        case V2piBasis::AtBound: return "at_bound";
        case V2piBasis::Borrowed: return "borrowed";
        case V2piBasis::Measured: break;
    }
    return "measured";
}

json Calibration::toJson() const {
    json basis = nullptr;
    if (!v2piBasis.empty()) {
        basis = json::array();
        for (V2piBasis b : v2piBasis) basis.push_back(v2piBasisName(b));
    }
    return {{"v2pi_v", v2piV},
            {"v2pi_basis", basis},
            {"v2pi_uncertainty_v", v2piUncertaintyV.empty() ? json(nullptr) : json(v2piUncertaintyV)},
            {"crosstalk", matrixJson(crosstalk)},
            {"crosstalk_uncertainty", matrixJson(crosstalkUncertainty)},
            {"reads", reads},
            {"reduced_chi_square", std::isfinite(reducedChiSquare) ? json(reducedChiSquare) : json(nullptr)}};
}

Calibration calibrationFromJson(const json& k, const std::string& origin, double fullScaleV) {
    using namespace json_fields;
    if (!k.is_object()) throw InputError(origin + ": field 'calibration' must be an object");
    Calibration c;
    if (!k.contains("v2pi_v") && k.contains("full_scale_phase_rad") && fullScaleV > 0) {
        // a hold session from before the calibration had volts
        const std::vector<double> s = numbers(k, "full_scale_phase_rad", origin);
        for (double x : s)
            if (!(x > 0 && std::isfinite(x))) throw InputError(origin + ": full_scale_phase_rad must be positive rad");
        c = Calibration::fromFullScalePhase(s, fullScaleV);
        return c;
    }
    c.v2piV = numbers(k, "v2pi_v", origin);
    for (double v : c.v2piV)
        if (!(v > 0 && std::isfinite(v))) throw InputError(origin + ": field 'v2pi_v' entries must be positive volts");
    const int n = c.ringCount();
    if (k.contains("v2pi_basis") && !k["v2pi_basis"].is_null()) {
        const json& b = k["v2pi_basis"];
        if (!b.is_array() || static_cast<int>(b.size()) != n)
            throw InputError(origin + ": field 'v2pi_basis' must be an array with one entry per ring");
        for (const json& e : b) {
            const std::string name = e.is_string() ? e.get<std::string>() : "";
            bool known = false;
            for (V2piBasis v : {V2piBasis::Measured, V2piBasis::AtBound, V2piBasis::Borrowed})
                if (name == v2piBasisName(v)) {
                    c.v2piBasis.push_back(v);
                    known = true;
                }
            if (!known)
                throw InputError(origin + ": field 'v2pi_basis' entries must be measured, at_bound or borrowed");
        }
    }
    if (k.contains("v2pi_uncertainty_v") && !k["v2pi_uncertainty_v"].is_null()) {
        c.v2piUncertaintyV = numbers(k, "v2pi_uncertainty_v", origin);
        if (static_cast<int>(c.v2piUncertaintyV.size()) != n)
            throw InputError(origin + ": field 'v2pi_uncertainty_v' needs one entry per ring");
    }
    if (k.contains("crosstalk")) {
        c.crosstalk = matrixFrom(k["crosstalk"], n, "crosstalk", origin);
        for (int i = 0; i < c.crosstalk.rows(); ++i)
            if (std::fabs(c.crosstalk(i, i) - 1.0) > 1e-9)
                throw InputError(origin + ": field 'crosstalk' must have 1 on its diagonal");
    }
    if (k.contains("crosstalk_uncertainty"))
        c.crosstalkUncertainty = matrixFrom(k["crosstalk_uncertainty"], n, "crosstalk_uncertainty", origin);
    if (k.contains("reduced_chi_square") && !k["reduced_chi_square"].is_null()) {
        if (!k["reduced_chi_square"].is_number() || !(k["reduced_chi_square"].get<double>() >= 0))
            throw InputError(origin + ": field 'reduced_chi_square' must be a number, zero or more");
        c.reducedChiSquare = k["reduced_chi_square"].get<double>();
    }
    if (k.contains("reads")) {
        if (!k["reads"].is_number_integer() || k["reads"].get<long>() < 0)
            throw InputError(origin + ": field 'reads' must be a count");
        c.reads = k["reads"].get<long>();
    }
    return c;
}

}  // namespace ringalign
