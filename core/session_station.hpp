#pragma once
// The part of a session record that a station and the user give, the same
// for every kind of run (align, hold): when, what was measured and by whom,
// with which software, on which instruments, in which units, calibrated how.
#include <nlohmann/json.hpp>

#include "session.hpp"
#include "station.hpp"

namespace ringalign {

// created_utc now, labels, software_version, station (its description),
// board_firmware, laser_idn, drop_unit / thru_unit, profile, calibration (the
// station's detector chain) and chip (simulators). Method, target and
// parameters are the caller's.
Session sessionHeaderFor(const Station& station, const SessionLabels& labels, const nlohmann::json& profile);

}  // namespace ringalign
