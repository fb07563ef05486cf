#pragma once
// A session as an HDF5 file, for people who analyse in Python, MATLAB or Igor
// (through Debian's libhdf5, C API). Kept out of core so that core's pure
// layer, its sanitizer builds and its fuzzers carry no HDF5.
//
// Layout:
//   /                 attributes: every key of sessionMetadata (sample_id,
//                     operator, notes, software_version, ..., complete) plus
//                     schema_version, parameters, result, chip, metrics_before,
//                     metrics_after. Text as UTF-8 strings, target_nm as a
//                     double (NaN unknown), complete and schema_version as
//                     integers, JSON objects as their compact JSON text ("null"
//                     when absent).
//   /reads            one row per read, a compound of stage (fixed-length
//                     string), time_s, drop, thru, codes (an array of one code
//                     per ring); attributes drop_unit, thru_unit.
//   /spectrum_before, /spectrum_after
//                     groups of wavelength_nm, drop_db, thru_db (1-D doubles,
//                     empty when not measured), each with a "unit" attribute.
#include <string>

#include "session.hpp"

namespace ringalign {

// Atomic like saveSession: a temporary file beside `path`, renamed over it
// when complete. Throws FileError (alignment_run.hpp) naming the path and
// what HDF5 reported; on failure nothing is left at `path` that was not there.
void writeSessionHdf5(const Session& session, const std::string& path);

}  // namespace ringalign
