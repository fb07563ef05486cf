// `ringalign tables`: the paper's Tables I-III re-done on the simulated demo wafer.
#include <iostream>
#include <memory>

#include "cli_app.hpp"
#include "error.hpp"
#include "paper_tables.hpp"

namespace ringalign::cli {

namespace {

struct TablesOptions {
    std::string method = "paper";
    int repeats = 50;
    double crosstalk = 0;
    CLI::Option* crosstalkOption = nullptr;
    bool json = false;
};

}  // namespace

Command addTablesCommand(CLI::App& root) {
    auto o = std::make_shared<TablesOptions>();
    CLI::App* c = root.add_subcommand(
        "tables",
        "The paper's Tables I-III on the simulated demo wafer: dies A-D at 1547.6-1552.0 nm, repeated "
        "alignments of die C at 1550.6 nm, die B stepped across 1547.2-1549.3 nm");
    addMethodOption(*c, o->method);
    c->add_option("--repeats", o->repeats, "Alignments of die C from the same start, with new detector noise each")
        ->type_name("N")
        ->check(numberIn(1, 100000))
        ->capture_default_str();
    o->crosstalkOption =
        c->add_option("--crosstalk", o->crosstalk,
                      "The dies' nearest-neighbour thermal crosstalk instead of their own 2-5 %: a fraction in [0, 1); "
                      "rings d apart get X^d, heaters keep their spare range")
            ->type_name("X")
            ->check(CLI::Range(0.0, 0.999));
    c->add_flag("--json", o->json, "Print the tables as one JSON object");
    c->footer(kExitCodesHelp);
    return {c, [o] {
                return runReportingErrors("tables", [&] {
                    PaperTablesOptions options;
                    options.method = methodFromName(o->method);
                    options.repeatTrials = o->repeats;
                    if (o->crosstalkOption->count()) options.crosstalk = o->crosstalk;
                    const PaperTables tables = computePaperTables(options);
                    if (o->json)
                        std::cout << tables.toJson().dump() << std::endl;
                    else
                        std::cout << tables.toText();
                    return kExitOk;
                });
            }};
}

}  // namespace ringalign::cli
