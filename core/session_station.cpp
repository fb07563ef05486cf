#include "session_station.hpp"

#include "chip.hpp"
#include "version.hpp"

namespace ringalign {

Session sessionHeaderFor(const Station& station, const SessionLabels& labels, const nlohmann::json& profile) {
    Session header;
    header.createdUtc = utcTimestampNow();
    header.labels = labels;
    header.softwareVersion = softwareVersion();
    header.station = station.description();
    const StationIdentity identity = station.identity();
    header.boardFirmware = identity.boardFirmware;
    header.laserIdn = identity.laserIdn;
    header.dropUnit = header.thruUnit = station.readingUnit();
    header.profile = profile;
    if (const DetectorChain* chain = station.detectorChain()) header.calibration = detectorToJson(*chain);
    if (const SimulatedChip* sim = station.simulatedChip()) header.chip = nlohmann::json::parse(chipToJson(sim->spec()));
    return header;
}

}  // namespace ringalign
