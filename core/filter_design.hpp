#pragma once
#include <string>
#include <vector>

namespace ringalign {

// A series-coupled N-ring filter as data. Couplers are numbered from the
// input bus: kappa[0] couples the input bus to ring 1, kappa[N] ring N to the
// drop bus. All rings share length and waveguide.
struct FilterDesign {
    std::string name;
    std::vector<double> kappa;  // field cross-coupling of couplers 0..N, in (0,1)
    double ringLengthUm = 0;
    double neff = 0;            // effective index at lambda0Nm
    double ng = 0;              // group index
    double lambda0Nm = 1550;    // where neff is given
    double lossDbPerCm = 0;     // propagation loss

    int ringCount() const { return static_cast<int>(kappa.size()) - 1; }
    // Round-trip field transmission of one ring.
    double roundTripAmplitude() const;
    // neff(lambda) = neff0 - (ng - neff0)(lambda - lambda0)/lambda0
    double effectiveIndex(double wavelengthNm) const;
    // Unwrapped round-trip phase 2*pi*neff(lambda)*L/lambda of an unperturbed ring.
    double roundTripPhaseRad(double wavelengthNm) const;
    // lambda0^2/(ng L): the spacing of resonances near lambda0.
    double fsrEstimateNm() const;
    // Throws InputError naming the first field that is missing or unphysical.
    void validate() const;
};

// Parses a design from JSON text (the README's design-file keys: kappa, ring_length_um,
// neff, ng, lambda0_nm, loss_db_per_cm, optional name). Throws InputError.
FilterDesign designFromJson(const std::string& jsonText, const std::string& origin = "design");
std::string designToJson(const FilterDesign& design);

// "paper5", "tworing" (shipped in resources/designs) or a path to a JSON file.
FilterDesign loadDesign(const std::string& nameOrPath);
std::vector<std::string> builtinDesignNames();

// Reads a whole text file; throws InputError if it cannot.
std::string readTextFile(const std::string& path);

}  // namespace ringalign
