#include "command_line.h"

#include <algorithm>
#include <cctype>
#include <cstdio>

#include "host_io.h"

namespace easecam::host {

namespace {

std::string lower(std::string s) {
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

// Optimal string alignment distance: insertions, deletions, substitutions and swaps of two
// neighbours ("--fromat") each cost one.
std::size_t edit_distance(const std::string& a, const std::string& b) {
    std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
    for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
    for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i)
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
            d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
            if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
                d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
        }
    return d[a.size()][b.size()];
}

std::string without_dashes(const std::string& s) { return s.substr(std::min(s.find_first_not_of('-'), s.size())); }

// The names a command's user may type: its options (not the hidden deprecated spellings).
std::vector<std::string> option_names(const CLI::App& cmd) {
    std::vector<std::string> names;
    for (const CLI::Option* opt : cmd.get_options()) {
        if (opt->get_group().empty()) continue;
        for (const std::string& n : opt->get_lnames()) names.push_back("--" + n);
        for (const std::string& n : opt->get_snames()) names.push_back("-" + n);
    }
    return names;
}

std::vector<std::string> command_names(const CLI::App& app) {
    std::vector<std::string> names;
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
        names.push_back(sub->get_name());
    return names;
}

std::string did_you_mean(const std::vector<std::string>& names) {
    if (names.empty()) return "";
    std::string text = "; did you mean ";
    for (std::size_t i = 0; i < names.size(); ++i)
        text += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + ("'" + names[i] + "'");
    return text + "?";
}

CLI::App* find_command(CLI::App& parent, const std::string& name) {
    for (CLI::App* sub : parent.get_subcommands([](CLI::App*) { return true; }))
        if (sub->get_name() == name) return sub;
    return nullptr;
}

// A word on the command line that is an option, not a value such as "-2.5".
bool looks_like_option(const std::string& word) {
    return word.size() > 1 && word[0] == '-' && !std::isdigit(static_cast<unsigned char>(word[1])) && word[1] != '.';
}

int report_parse_error(CLI::App& app, const CLI::ParseError& error) {
    // The command being parsed when CLI11 stopped: its prefix on every line, its names suggested.
    CLI::App* cmd = &app;
    std::string chain;
    while (!cmd->get_subcommands().empty()) {
        cmd = cmd->get_subcommands().front();
        chain += (chain.empty() ? "" : " ") + cmd->get_name();
    }
    const std::string command = chain.substr(0, chain.find(' '));
    const std::string help_hint = " (see 'easecam help" + (chain.empty() ? std::string() : " " + chain) + "')";
    std::vector<std::string> problems;
    for (const std::string& word : app.remaining(true)) {
        if (looks_like_option(word)) {
            const std::string name = word.substr(0, word.find('='));
            problems.push_back("unknown option '" + name + "'" + did_you_mean(closest_names(name, option_names(*cmd))));
        } else if (!command_names(*cmd).empty() && cmd->get_subcommands().empty() && problems.empty()) {
            problems.push_back("unknown command '" + word + "'" + did_you_mean(closest_names(word, command_names(*cmd))));
            break;  // the rest are its arguments
        } else {
            problems.push_back("unexpected argument '" + word + "'");
        }
    }
    const std::string what = error.what();
    // CLI11 stops at the first problem it checks, often the missing command or option that an
    // unknown word above stands for; say it too when it is news.
    if (what == "A subcommand is required") {
        if (problems.empty())
            problems.push_back(cmd == &app ? "give a command" : "give one of: " + CLI::detail::join(command_names(*cmd), ", "));
    } else if (!dynamic_cast<const CLI::ExtrasError*>(&error) || problems.empty()) {  // its name is the app's
        problems.push_back(what);
    }
    for (std::size_t i = 0; i < problems.size(); ++i)
        report_error(command, problems[i] + (i + 1 == problems.size() ? help_hint : ""));
    return kExitUsage;
}

}  // namespace

std::vector<std::string> closest_names(const std::string& typed, const std::vector<std::string>& known) {
    const std::string body = lower(without_dashes(typed));
    if (body.empty()) return {};
    // Short names are all one edit apart ("-x" from "-o"): for them only a change of case counts.
    const std::size_t limit = body.size() < 3 ? 0 : body.size() <= 5 ? 1 : body.size() <= 9 ? 2 : 3;
    std::size_t best = limit + 1;
    std::vector<std::string> names;
    for (const std::string& name : known) {
        const std::string candidate = lower(name);
        const bool same_dashes = typed.size() - without_dashes(typed).size() == name.size() - without_dashes(name).size();
        std::size_t d = edit_distance(lower(typed), candidate);
        if (body.size() >= 3 && without_dashes(candidate).rfind(body, 0) == 0)  // a prefix ("--form")
            d = std::min<std::size_t>(d, same_dashes ? 1 : 2);
        if (d > limit || d > best) continue;
        if (d < best) names.clear();
        best = d;
        if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
    }
    if (names.size() > 3) names.resize(3);
    return names;
}

void register_help(CLI::App& app, CommandResult& result) {
    auto words = std::make_shared<std::vector<std::string>>();
    CLI::App* cmd = app.add_subcommand("help", "Show the help of easecam or of one command, e.g. easecam help export");
    cmd->add_option("COMMAND", *words, "The command (and its subcommand, e.g. config set)");
    cmd->callback([&app, &result, words] {
        CLI::App* target = &app;
        std::string name = app.get_name();
        for (const std::string& word : *words) {
            CLI::App* sub = find_command(*target, word);
            if (!sub) {
                const std::string what = target == &app ? "unknown command '" + word + "'"
                                                        : "'" + target->get_name() + "' has no command '" + word + "'";
                result.exit_code = report_error(
                    "help", what + did_you_mean(closest_names(word, command_names(*target))) + " (see 'easecam help')",
                    kExitUsage);
                return;
            }
            target = sub;
            name += " " + word;
        }
        // The formatter itself: app.help() would describe the command being run, `help`.
        std::fputs(target->get_formatter()->make_help(target, name, CLI::AppFormatMode::Normal).c_str(), stdout);
        result.exit_code = kExitOk;
    });
}

int run_command_line(CLI::App& app, const CommandResult& result, int argc, const char* const* argv) {
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::Success& e) {  // e.g. export --list-formats
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        return report_parse_error(app, e);
    }
    return result.exit_code;
}

}  // namespace easecam::host
