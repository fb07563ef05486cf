#include "hold_run.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include "alignment_run.hpp"
#include "chip.hpp"
#include "chip_station.hpp"
#include "error.hpp"
#include "filter_response.hpp"
#include "session.hpp"
#include "session_result.hpp"
#include "session_station.hpp"

namespace ringalign {

using nlohmann::json;

namespace {

// Simulated time: waiting lets the chip's time (and its drift) move on.
class SimulatedHoldClock : public HoldClock {
public:
    explicit SimulatedHoldClock(ChipStation& station) : station_(station) {}
    double nowS() override { return station_.timeS(); }
    void waitUntilS(double tS) override {
        if (tS > station_.timeS()) station_.idleS(tS - station_.timeS());
    }

private:
    ChipStation& station_;
};

// The true drop of a simulated chip over the locked time, step by step of simulated time.
struct TruthScore {
    bool counting = false;
    double total = 0, within02 = 0, within05 = 0, worstDb = 0;
    double startK = 0, lowK = 0, highK = 0;

    void start(const ChipStation& s) {
        counting = true;
        startK = lowK = highK = s.temperatureChangeK();
    }
    void step(const ChipStation& s, double seconds) {
        if (!counting) return;
        const double shortfall = s.dropShortfallDb();
        total += seconds;
        if (shortfall <= 0.2) within02 += seconds;
        if (shortfall <= 0.5) within05 += seconds;
        worstDb = std::max(worstDb, shortfall);
        lowK = std::min(lowK, s.temperatureChangeK());
        highK = std::max(highK, s.temperatureChangeK());
    }
};

json nullable(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json holdParametersJson(const HoldRunOptions& o) {
    const HoldOptions& h = o.hold;
    return {{"seconds", o.seconds},
            {"start_codes", o.startCodes},
            {"alignment", alignmentParametersJson(o.alignment)},
            {"max_reads_per_second", h.maxReadsPerSecond},
            {"full_scale_phase_rad", h.fullScalePhaseRad},
            {"dither_noise_multiple", h.ditherNoiseMultiple},
            {"edge_noise_multiple", h.edgeNoiseMultiple},
            {"max_probe_loss_fraction", h.maxProbeLossFraction},
            {"lost_fraction", h.lostFraction}};
}

// The highest code whose voltage stays within the station's limit.
double codeLimitOf(const Station& station) {
    double lo = 0, hi = station.codeMax();
    if (station.voltageForCode(hi) <= station.voltageLimitV() + 1e-12) return hi;
    while (hi - lo > 0.5) {
        const double mid = std::floor((lo + hi) / 2);
        if (mid == lo) break;
        (station.voltageForCode(mid) <= station.voltageLimitV() + 1e-12 ? lo : hi) = mid;
    }
    return lo;
}

}  // namespace

json HoldRun::toJson() const {
    const double locked = hold.seconds;
    json events = json::array();
    for (const RelockEvent& e : hold.relocks)
        events.push_back({{"ring", e.ring}, {"time_s", e.timeS}, {"upward", e.upward}, {"reads", e.reads}});
    json j = {{"held", held()},
              {"lost", hold.lost},
              {"aborted", hold.aborted},
              {"station", station},
              {"target_nm", targetNm},
              {"aligned_first", aligned},
              {"alignment_reads", alignmentReads},
              {"seconds", locked},
              {"reads", hold.lockReads},
              {"reads_per_second", locked > 0 ? json(hold.lockReads / locked) : json(nullptr)},
              {"calibration_reads", hold.calibrationReads},
              {"total_reads", alignmentReads + hold.reads},
              {"relocks", hold.relocks.size()},
              {"relock_events", events},
              {"realignments", hold.realignments},
              {"cycles", hold.cycles},
              {"common_balances", hold.commonBalances},
              {"fraction_within_0_2_db", nullable(fractionWithin02Db)},
              {"fraction_within_0_5_db", nullable(fractionWithin05Db)},
              {"worst_shortfall_db", nullable(worstShortfallDb)},
              {"worst_reading_shortfall_db", hold.worstReadingShortfallDb},
              {"temperature_change_k", nullable(temperatureChangeK)},
              {"temperature_span_k", nullable(temperatureSpanK)},
              {"reference_drop", hold.referenceDrop},
              {"noise_fraction", hold.noiseFraction},
              {"codes", hold.codes},
              {"voltages_v", voltagesV},
              {"calibration", nullptr}};
    if (!hold.fullScalePhaseRad.empty() && fullScaleV > 0) {
        Calibration k = Calibration::fromFullScalePhase(hold.fullScalePhaseRad, fullScaleV);
        k.reads = hold.calibrationReads;
        j["calibration"] = k.toJson();
    }
    if (!chip.is_null()) j["chip"] = chip;
    return j;
}

HoldRun runHold(Station& station, const HoldRunOptions& o) {
    if (!(o.targetNm > 0 && std::isfinite(o.targetNm))) throw InputError("target wavelength must be positive nm");
    if (!o.startCodes.empty() && static_cast<int>(o.startCodes.size()) != station.ringCount())
        throw InputError("the start session holds " + std::to_string(o.startCodes.size()) + " codes for " +
                         std::to_string(station.ringCount()) + " rings");
    HoldRun run;
    run.station = station.description();
    run.targetNm = o.targetNm;
    const SimulatedChip* sim = station.simulatedChip();
    if (sim) run.chip = json::parse(chipToJson(sim->spec()));
    run.fullScaleV = station.voltageForCode(station.codeMax());
    ChipStation* chipStation = dynamic_cast<ChipStation*>(&station);

    Session header = sessionHeaderFor(station, o.labels, o.profile);
    header.method = "hold";
    header.targetNm = o.targetNm;
    header.parameters = holdParametersJson(o);
    std::unique_ptr<SessionJournal> journal;
    if (!o.sessionPath.empty())
        sessionFileWrite([&] { journal = std::make_unique<SessionJournal>(o.sessionPath, header); });

    std::unique_ptr<HoldClock> clock;
    if (chipStation)
        clock = std::make_unique<SimulatedHoldClock>(*chipStation);
    else
        clock = std::make_unique<SteadyHoldClock>();
    const double startS = clock->nowS();
    station.setReadObserver([&](const std::string& stage, const std::vector<double>& codes, const Reading& reading) {
        const double t = clock->nowS() - startS;
        if (journal) sessionFileWrite([&] { journal->append({stage, codes, reading, t}); });
        if (o.progress) o.progress(stage, codes, reading, t);
    });
    TruthScore score;
    if (chipStation) chipStation->setTimeObserver([&](double dt) { score.step(*chipStation, dt); });
    struct Reset {
        Station& station;
        ChipStation* chip;
        ~Reset() {
            station.setReadObserver(nullptr);
            if (chip) chip->setTimeObserver(nullptr);
        }
    } reset{station, chipStation};

    HoldOptions h = o.hold;
    if (h.codeLimit < 0) h.codeLimit = codeLimitOf(station);
    // the design the alignment knows tells the lock how the rings pull on each other
    const std::optional<FilterDesign>& design = o.alignment.fast.model.design;
    if (h.designLogCurvature.size() == 0 && design && design->ringCount() == station.ringCount())
        h.designLogCurvature = alignedLogDropCurvature(FilterResponse(*design));
    double lockStartS = 0;
    h.lockStarted = [&] {
        lockStartS = clock->nowS();
        if (chipStation) score.start(*chipStation);
        if (o.hold.lockStarted) o.hold.lockStarted();
    };
    h.keepGoing = [&] {
        if (o.stopRequested && o.stopRequested()) return false;
        return !(o.seconds > 0) || clock->nowS() - lockStartS < o.seconds;
    };

    auto finishJournal = [&](const std::string& error) {
        if (!journal) return;
        Session s = header;
        s.result = run.toJson();
        s.result.erase("chip");  // the session holds it once, at the top
        if (!error.empty()) s.result["error"] = error;
        sessionFileWrite([&] { journal->finish(s); });
    };
    try {
        station.setWavelengthNm(o.targetNm);
        if (o.startCodes.empty()) {
            const AlignmentResult aligned = align(station, o.alignment);
            run.aligned = true;
            run.alignmentReads = aligned.reads;
            if (aligned.aborted) {
                run.hold.aborted = true;
                run.hold.codes = station.codes();
            }
        } else {
            station.setCodes(o.startCodes);
        }
        if (!run.hold.aborted) run.hold = holdAlignment(station, *clock, h);
        if (o.lockEnded) o.lockEnded();
    } catch (const DeviceError& e) {
        // the heaters stay as they are: the board keeps its codes (or its watchdog acts)
        try {
            finishJournal(e.what());
        } catch (const std::exception&) {
        }
        throw;
    }
    run.voltagesV = station.voltagesV();
    if (chipStation && score.total > 0) {
        run.fractionWithin02Db = score.within02 / score.total;
        run.fractionWithin05Db = score.within05 / score.total;
        run.worstShortfallDb = score.worstDb;
        run.temperatureChangeK = chipStation->temperatureChangeK() - score.startK;
        run.temperatureSpanK = score.highK - score.lowK;
    }
    finishJournal("");
    return run;
}

SessionSettings sessionSettings(const std::string& sessionPath, int ringCount, double fullScaleV) {
    const Session s = loadSession(sessionPath);
    SessionSettings out;
    out.targetNm = s.targetNm;
    const json& r = s.result;
    out.codes = sessionResultFromJson(r, sessionPath).codes;
    if (out.codes.empty() && !s.reads.empty()) {
        out.codes = s.reads.back().codes;  // a journal cut off: where the run last was
    }
    if (out.codes.empty()) throw InputError(sessionPath + ": holds no heater codes");
    if (ringCount > 0 && static_cast<int>(out.codes.size()) != ringCount)
        throw InputError(sessionPath + ": holds " + std::to_string(out.codes.size()) + " heater codes, the station has " +
                         std::to_string(ringCount) + " rings");
    for (double c : out.codes)
        if (!(c >= 0 && std::isfinite(c))) throw InputError(sessionPath + ": heater codes must be zero or positive");
    out.calibration = sessionCalibration(s, sessionPath, fullScaleV);
    if (out.calibration.ringCount() != static_cast<int>(out.codes.size())) out.calibration = {};
    return out;
}

Calibration sessionCalibration(const Session& session, const std::string& origin, double fullScaleV) {
    const json& r = session.result;
    if (!r.is_object() || !r.contains("calibration") || !r["calibration"].is_object()) return {};
    const json& k = r["calibration"];
    if (!k.contains("v2pi_v") && !(k.contains("full_scale_phase_rad") && fullScaleV > 0)) return {};
    return calibrationFromJson(k, origin + ": result field 'calibration'", fullScaleV);
}

}  // namespace ringalign
