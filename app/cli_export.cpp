// `ringalign export`: a session file (or a journal) in the formats other tools
// read: HDF5 (export/session_hdf5.hpp), and the spectra as CSV with the
// session's metadata as "#" lines.
#include <iostream>
#include <memory>

#include "alignment_run.hpp"  // FileError
#include "cli_app.hpp"
#include "error.hpp"
#include "session.hpp"
#include "session_hdf5.hpp"

namespace ringalign::cli {

namespace {

struct ExportOptions {
    std::string sessionPath;
    std::string csvPath;
    std::string hdf5Path;
};

// A file that cannot be written is a file error (exit 3), not bad input.
template <class F>
void writing(F&& write) {
    try {
        write();
    } catch (const InputError& e) {
        throw FileError(e.what());
    }
}

int run(const ExportOptions& o) {
    if (o.csvPath.empty() && o.hdf5Path.empty()) throw UsageError("choose what to write: --hdf5 FILE and/or --csv FILE");
    const Session session = loadSession(o.sessionPath);  // InputError: exit 2
    if (!o.csvPath.empty())
        writing([&] {
            for (const std::string& path : exportSessionSpectraCsv(session, o.csvPath))
                std::cout << "wrote " << path << '\n';
        });
    if (!o.hdf5Path.empty()) {
        writeSessionHdf5(session, o.hdf5Path);  // FileError: exit 3
        std::cout << "wrote " << o.hdf5Path << '\n';
    }
    return kExitOk;
}

}  // namespace

Command addExportCommand(CLI::App& root) {
    auto o = std::make_shared<ExportOptions>();
    CLI::App* c = root.add_subcommand(
        "export",
        "Write a session file (or a journal) in other formats, with what it says was measured.\n"
        "  ringalign export SESSION [--hdf5 FILE] [--csv FILE]");
    c->add_option("session", o->sessionPath, "Session file or journal to read")
        ->required()
        ->type_name("SESSION");
    c->add_option("--csv", o->csvPath,
                  "Write the spectrum after the run as wavelength_nm,drop_db,thru_db to FILE (and the one before "
                  "to NAME-initial.csv), the session's metadata first as '# key: value' lines")
        ->type_name("FILE");
    c->add_option("--hdf5", o->hdf5Path,
                  "Write the session as HDF5 to FILE: /reads (one row per read: stage, time_s, drop, thru, "
                  "codes), /spectrum_before and /spectrum_after (wavelength_nm, drop_db, thru_db), the "
                  "metadata as attributes of the root group")
        ->type_name("FILE");
    c->footer(kExitCodesHelp);
    return {c, [o] { return runReportingErrors("export", [&] { return run(*o); }); }};
}

}  // namespace ringalign::cli
