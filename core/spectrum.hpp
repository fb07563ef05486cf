#pragma once
#include <string>
#include <vector>

#include "filter_response.hpp"

namespace ringalign {

// A drop/through spectrum, computed or measured, in dB of the input power.
struct Spectrum {
    std::vector<double> wavelengthNm;
    std::vector<double> dropDb;
    std::vector<double> thruDb;
    size_t size() const { return wavelengthNm.size(); }
    bool empty() const { return wavelengthNm.empty(); }
};

// 10 log10(p), with a floor at -300 dB so that a zero reading stays finite.
double powerToDb(double power);

// Spectrum of the filter with ring i's phase = design phase(lambda) + extraPhaseRad[i]
// (fabrication offsets plus what the heaters add). An empty extraPhaseRad means none.
Spectrum computeSpectrum(const FilterResponse& response, double startNm, double stopNm, int points,
                         const std::vector<double>& extraPhaseRad = {});

// Writes wavelength_nm,drop_db,thru_db with a header line; throws InputError.
// Each of commentLines goes first as its own line, after "# " (what was
// measured: sessionCsvComments); a newline in one is written as "\n".
void writeSpectrumCsv(const Spectrum& spectrum, const std::string& path,
                      const std::vector<std::string>& commentLines = {});
// Reads what writeSpectrumCsv writes (skipping the "#" lines before the
// header); throws InputError naming the line.
Spectrum readSpectrumCsv(const std::string& path);

}  // namespace ringalign
