#include "spectrum.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "error.hpp"
#include "fast_trig.hpp"

namespace ringalign {

double powerToDb(double power) { return power > 1e-30 ? 10.0 * std::log10(power) : -300.0; }

Spectrum computeSpectrum(const FilterResponse& response, double startNm, double stopNm, int points,
                         const std::vector<double>& extraPhaseRad) {
    const int n = response.ringCount();
    if (points < 2) throw InputError("spectrum needs at least 2 points");
    if (!(stopNm > startNm) || !(startNm > 0)) throw InputError("spectrum needs 0 < start < stop");
    if (!extraPhaseRad.empty() && static_cast<int>(extraPhaseRad.size()) != n)
        throw InputError("extra phases: " + std::to_string(extraPhaseRad.size()) + " given for " +
                         std::to_string(n) + " rings");
    // exp(-j(phi0 + extra_i)) = exp(-j phi0) exp(-j extra_i): one sincos per wavelength
    std::vector<double> extraCos(n, 1.0), extraSin(n, 0.0), c(n), s(n);
    for (int i = 0; i < n && !extraPhaseRad.empty(); ++i) sinCos(extraPhaseRad[i], extraSin[i], extraCos[i]);

    Spectrum out;
    out.wavelengthNm.resize(points);
    out.dropDb.resize(points);
    out.thruDb.resize(points);
    const FilterDesign& design = response.design();
    const double step = (stopNm - startNm) / (points - 1);
    for (int p = 0; p < points; ++p) {
        const double wavelengthNm = startNm + step * p;
        double s0, c0;
        sinCos(design.roundTripPhaseRad(wavelengthNm), s0, c0);
        for (int i = 0; i < n; ++i) {  // cos(a+b), sin(a+b)
            c[i] = c0 * extraCos[i] - s0 * extraSin[i];
            s[i] = s0 * extraCos[i] + c0 * extraSin[i];
        }
        std::complex<double> d0, n0;
        response.denominator(c.data(), s.data(), d0, n0);
        const double d2 = std::norm(d0);
        out.wavelengthNm[p] = wavelengthNm;
        out.dropDb[p] = powerToDb(response.dropNumerator() / d2);
        out.thruDb[p] = powerToDb(std::norm(n0) / d2);
    }
    return out;
}

void writeSpectrumCsv(const Spectrum& spectrum, const std::string& path,
                      const std::vector<std::string>& commentLines) {
    const std::string tmp = path + ".tmp";
    {
        std::ofstream out(tmp);
        if (!out) throw InputError(path + ": cannot write");
        for (const std::string& comment : commentLines) {
            out << "# ";
            for (char c : comment) out << (c == '\n' ? std::string("\\n") : std::string(1, c));
            out << '\n';
        }
        out << "wavelength_nm,drop_db,thru_db\n";
        char line[96];
        for (size_t i = 0; i < spectrum.size(); ++i) {
            std::snprintf(line, sizeof line, "%.6f,%.6f,%.6f\n", spectrum.wavelengthNm[i], spectrum.dropDb[i],
                          spectrum.thruDb[i]);
            out << line;
        }
        out.flush();
        if (!out) throw InputError(path + ": write failed");
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) throw InputError(path + ": cannot replace file");
}

Spectrum readSpectrumCsv(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw InputError(path + ": cannot open file");
    std::string line;
    int lineNo = 1;
    bool haveLine = static_cast<bool>(std::getline(in, line));
    while (haveLine && line.rfind('#', 0) == 0) {  // what was measured, before the header
        haveLine = static_cast<bool>(std::getline(in, line));
        ++lineNo;
    }
    if (!haveLine || line.rfind("wavelength_nm,drop_db,thru_db", 0) != 0)
        throw InputError(path + ": line " + std::to_string(lineNo) + ": expected header wavelength_nm,drop_db,thru_db");
    Spectrum s;
    while (std::getline(in, line)) {
        ++lineNo;
        if (line.empty()) continue;
        double w, d, t;
        char extra;
        if (std::sscanf(line.c_str(), "%lf,%lf,%lf %c", &w, &d, &t, &extra) != 3 || !std::isfinite(w) ||
            !std::isfinite(d) || !std::isfinite(t))
            throw InputError(path + ": line " + std::to_string(lineNo) + ": expected three numbers");
        if (!s.empty() && !(w > s.wavelengthNm.back()))
            throw InputError(path + ": line " + std::to_string(lineNo) + ": wavelengths must increase");
        s.wavelengthNm.push_back(w);
        s.dropDb.push_back(d);
        s.thruDb.push_back(t);
    }
    return s;
}

}  // namespace ringalign
