// ringalign(1), written from the same CLI11 definition that parses the command
// line and prints --help, so the page lists exactly the options --help does.
#include <sstream>

#include "cli_app.hpp"

namespace ringalign::cli {

namespace {

// roff: backslashes and hyphens escaped, no line may start with a control character.
std::string roff(const std::string& text) {
    std::string out;
    bool lineStart = true;
    for (char ch : text) {
        if (lineStart && (ch == '.' || ch == '\'')) out += "\\&";
        if (ch == '\\')
            out += "\\e";
        else if (ch == '-')
            out += "\\-";
        else
            out += ch;
        lineStart = ch == '\n';
    }
    return out;
}

bool shown(const CLI::Option* o) { return !o->get_group().empty(); }

void writeOption(std::ostringstream& page, const CLI::Option& o) {
    std::string names = o.get_name(true, true);
    if (o.get_type_size() != 0 && !o.get_type_name().empty()) names += " " + o.get_type_name();
    page << ".TP\n.B " << roff(names) << "\n" << roff(o.get_description());
    if (!o.get_default_str().empty()) page << " (default: " << roff(o.get_default_str()) << ")";
    if (o.get_required()) page << " (required)";
    page << "\n";
}

void writeOptions(std::ostringstream& page, const CLI::App& app) {
    std::string group;
    for (const CLI::Option* o : app.get_options(shown)) {
        if (o->get_group() != group) {
            group = o->get_group();
            page << ".PP\n.I " << roff(group) << "\n";
        }
        writeOption(page, *o);
    }
}

// The first line of a description is its summary; indented lines after it are forms.
void writeDescription(std::ostringstream& page, const std::string& description) {
    std::istringstream lines(description);
    std::string line;
    bool first = true;
    while (std::getline(lines, line)) {
        if (!first) page << ".br\n";
        page << roff(line) << "\n";
        first = false;
    }
}

// The forms listed in the root's footer, without their heading and the closing hint.
std::string synopsis(const std::string& footer) {
    const std::string heading = "Forms:\n";
    const auto begin = footer.rfind(heading, 0) == 0 ? heading.size() : 0;
    return footer.substr(begin, footer.find("'ringalign COMMAND") - begin);
}

}  // namespace

std::string manPage(const CLI::App& root, const std::string& version) {
    std::ostringstream page;
    page << ".TH RINGALIGN 1 \"\" \"ringalign " << version << "\" \"User Commands\"\n"
         << ".SH NAME\nringalign \\- automatic resonance alignment of high\\-order microring filters\n"
         << ".SH SYNOPSIS\n.nf\n" << roff(synopsis(root.get_footer()))
         << ".fi\n.SH DESCRIPTION\n" << roff(root.get_description()) << "\n.PP\n"
         << "Without a command, ringalign opens its window.\n.SH OPTIONS\n";
    writeOptions(page, root);
    page << ".SH COMMANDS\n";
    for (const CLI::App* command : root.get_subcommands([](const CLI::App*) { return true; })) {
        page << ".SS " << roff(command->get_name()) << "\n";
        writeDescription(page, command->get_description());
        writeOptions(page, *command);
        const std::string footer = command->get_footer();
        const auto exitCodes = footer.find(kExitCodesHelp);
        if (exitCodes != 0 && !footer.empty()) page << ".PP\n" << roff(footer.substr(0, exitCodes)) << "\n";
    }
    page << ".SH EXIT STATUS\n" << roff(kExitCodesHelp) << "\n"
         << ".SH FILES\n.TP\n.I ~/.local/share/RingAlign/RingAlign/runs/\nEvery run's session, journaled as it goes.\n"
         << ".TP\n.I ~/.config/RingAlign/RingAlign.conf\nThe window's remembered settings.\n";
    return page.str();
}

}  // namespace ringalign::cli
