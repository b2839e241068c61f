// easecam completion bash|zsh: prints a shell completion script made from this program's own
// commands and options (a hidden command). The package installs its output, made from the built
// binary at build time, so the completion cannot fall behind the command line (docs/packaging.md).
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "commands.h"
#include "link_options.h"

namespace easecam::host {

namespace {

struct OptionSpec {
    std::vector<std::string> names;    // "-o", "--output"
    bool takes_value = false;
    std::vector<std::string> choices;  // from a CLI::IsMember check, else empty
    std::string description;
};

// One level of the command tree: the program itself (path ""), a command (" extract") or a
// command's command (" config get"). Paths start with a space so each word adds " word".
struct LevelSpec {
    std::string path;
    std::vector<std::pair<std::string, std::string>> commands;  // name, description
    std::vector<OptionSpec> options;
    std::vector<std::string> positional_choices;
};

// Words a shell may take unquoted: anything else is left out of the lists rather than escaped.
bool shell_safe(const std::string& word) {
    if (word.empty()) return false;
    for (char c : word)
        if (!(std::isalnum(static_cast<unsigned char>(c)) || std::string_view("-_.,:/+=@%").find(c) != std::string_view::npos))
            return false;
    return true;
}

// CLI11 appends each check's description to the type name: IsMember's reads "{a,b,c}".
std::vector<std::string> choices_of(const CLI::Option& opt) {
    const std::string type = opt.get_type_name();
    const auto open = type.find(":{");
    const auto close = type.find('}', open);
    std::vector<std::string> choices;
    if (open == std::string::npos || close == std::string::npos) return choices;
    const std::string list = type.substr(open + 2, close - open - 2);
    for (std::size_t start = 0; start <= list.size();) {
        const auto comma = std::min(list.find(',', start), list.size());
        if (std::string word = list.substr(start, comma - start); shell_safe(word)) choices.push_back(word);
        start = comma + 1;
    }
    return choices;
}

std::string first_line(const std::string& text) { return text.substr(0, text.find('\n')); }

// Hidden commands and options (an empty group) are left out, this command among them.
void collect_levels(const CLI::App& app, const std::string& path, std::vector<LevelSpec>& levels) {
    LevelSpec level{path, {}, {}, {}};
    const auto subcommands = app.get_subcommands([](const CLI::App* sub) { return !sub->get_group().empty(); });
    for (const CLI::App* sub : subcommands) level.commands.emplace_back(sub->get_name(), first_line(sub->get_description()));
    for (const CLI::Option* opt : app.get_options([](const CLI::Option* o) { return !o->get_group().empty(); })) {
        if (opt->get_positional() && opt->get_snames().empty() && opt->get_lnames().empty()) {
            for (auto& choice : choices_of(*opt)) level.positional_choices.push_back(choice);
            continue;
        }
        OptionSpec spec;
        for (const auto& s : opt->get_snames()) spec.names.push_back("-" + s);
        for (const auto& l : opt->get_lnames()) spec.names.push_back("--" + l);
        spec.takes_value = opt->get_items_expected_max() > 0;  // a flag expects none
        spec.choices = choices_of(*opt);
        spec.description = first_line(opt->get_description());
        level.options.push_back(std::move(spec));
    }
    levels.push_back(std::move(level));
    for (const CLI::App* sub : subcommands) collect_levels(*sub, path + " " + sub->get_name(), levels);
}

std::string join(const std::vector<std::string>& words, const char* separator = " ") {
    std::string out;
    for (const auto& w : words) out += (out.empty() ? "" : separator) + w;
    return out;
}

// A single-quoted shell word.
std::string quoted(const std::string& text) {
    std::string out = "'";
    for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
}

// The case patterns that let the scripts' word loop descend into a command, one per level.
std::vector<std::string> descend_patterns(const std::vector<LevelSpec>& levels) {
    std::vector<std::string> patterns;
    for (const auto& level : levels)
        if (!level.path.empty()) patterns.push_back("\"" + level.path + "\"");
    return patterns;
}

// The arms of a level's `case "$prev"`, one per option with choices and one for all options
// with a free value (choices empty): after any of them the word is a value, never an option.
// `arm(pattern, choices)` writes one arm in the shell's syntax.
template <typename Arm>
std::string value_arms(const LevelSpec& level, Arm arm) {
    std::string arms;
    std::vector<std::string> free_value_names;
    for (const auto& opt : level.options) {
        if (!opt.takes_value) continue;
        if (opt.choices.empty())
            free_value_names.insert(free_value_names.end(), opt.names.begin(), opt.names.end());
        else
            arms += arm(join(opt.names, "|"), opt.choices);
    }
    if (!free_value_names.empty()) arms += arm(join(free_value_names, "|"), {});
    return arms;
}

std::string bash_script(const std::vector<LevelSpec>& levels) {
    std::string s =
        "# bash completion for easecam, made by `easecam completion bash` from its own command line\n"
        "_easecam() {\n"
        "    local cur=${COMP_WORDS[COMP_CWORD]} prev=${COMP_WORDS[COMP_CWORD-1]}\n"
        "    local cmdpath=\"\" opts=\"\" cmds=\"\" i\n"
        "    COMPREPLY=()\n"
        "    for ((i = 1; i < COMP_CWORD; i++)); do\n"
        "        case \"$cmdpath ${COMP_WORDS[i]}\" in\n"
        "            " + join(descend_patterns(levels), "|") + ") cmdpath+=\" ${COMP_WORDS[i]}\" ;;\n"
        "        esac\n"
        "    done\n"
        "    case \"$cmdpath\" in\n";
    for (const auto& level : levels) {
        std::vector<std::string> options, commands = level.positional_choices;
        for (const auto& [name, description] : level.commands) commands.push_back(name);
        s += "        \"" + level.path + "\")\n";
        for (const auto& opt : level.options)
            for (const auto& n : opt.names) options.push_back(n);
        // A free value: nothing here, so complete -o default offers file names.
        const std::string values = value_arms(level, [](const std::string& pattern, const std::vector<std::string>& choices) {
            return "                " + pattern + ") " +
                   (choices.empty() ? "" : "mapfile -t COMPREPLY < <(compgen -W \"" + join(choices) + "\" -- \"$cur\"); ") +
                   "return 0 ;;\n";
        });
        if (!values.empty()) s += "            case \"$prev\" in\n" + values + "            esac\n";
        s += "            opts=\"" + join(options) + "\" cmds=\"" + join(commands) + "\" ;;\n";
    }
    s += "    esac\n"
         "    if [[ $cur == -* ]]; then\n"
         "        mapfile -t COMPREPLY < <(compgen -W \"$opts\" -- \"$cur\")\n"
         "    elif [[ -n $cmds ]]; then\n"
         "        mapfile -t COMPREPLY < <(compgen -W \"$cmds\" -- \"$cur\")\n"
         "    fi\n"
         "}\n"
         "complete -o default -F _easecam easecam\n";
    return s;
}

// zsh: the same walk, with each option's and command's description shown beside it.
std::string zsh_entry(const std::string& name, const std::string& description) {
    std::string escaped;
    for (char c : name) escaped += c == ':' ? std::string("\\:") : std::string(1, c);
    return quoted(escaped + ":" + description);
}

std::string zsh_script(const std::vector<LevelSpec>& levels) {
    std::string s =
        "#compdef easecam\n"
        "# zsh completion for easecam, made by `easecam completion zsh` from its own command line\n"
        "_easecam() {\n"
        "  local cmdpath=\"\" prev=${words[CURRENT-1]} i\n"
        "  local -a opts cmds\n"
        "  for ((i = 2; i < CURRENT; i++)); do\n"
        "    case \"$cmdpath ${words[i]}\" in\n"
        "      (" + join(descend_patterns(levels), "|") + ") cmdpath+=\" ${words[i]}\" ;;\n"
        "    esac\n"
        "  done\n"
        "  case \"$cmdpath\" in\n";
    for (const auto& level : levels) {
        std::vector<std::string> options, commands;
        for (const auto& choice : level.positional_choices) commands.push_back(zsh_entry(choice, choice));
        for (const auto& [name, description] : level.commands) commands.push_back(zsh_entry(name, description));
        s += "    (\"" + level.path + "\")\n";
        for (const auto& opt : level.options)
            for (const auto& n : opt.names) options.push_back(zsh_entry(n, opt.description));
        const std::string values = value_arms(level, [](const std::string& pattern, const std::vector<std::string>& choices) {
            return "        (" + pattern + ") " + (choices.empty() ? "_files" : "compadd -- " + join(choices)) + "; return ;;\n";
        });
        if (!values.empty()) s += "      case \"$prev\" in\n" + values + "      esac\n";
        s += "      opts=(" + join(options) + ")\n      cmds=(" + join(commands) + ") ;;\n";
    }
    s += "  esac\n"
         "  if [[ $PREFIX == -* ]]; then\n"
         "    _describe -t options option opts\n"
         "  elif (( ${#cmds} )); then\n"
         "    _describe -t commands command cmds\n"
         "  else\n"
         "    _files\n"
         "  fi\n"
         "}\n"
         "_easecam \"$@\"\n";
    return s;
}

}  // namespace

void register_completion(CLI::App& app, CommandResult& result) {
    auto shell = std::make_shared<std::string>();
    CLI::App* cmd = app.add_subcommand("completion", "Print a bash or zsh completion script for easecam");
    cmd->group("");  // hidden: the package installs its output (docs/packaging.md)
    cmd->add_option("shell", *shell, "bash or zsh")->required()->check(CLI::IsMember({"bash", "zsh"}));
    cmd->callback([shell, &app, &result] {
        std::vector<LevelSpec> levels;
        collect_levels(app, "", levels);
        const std::string script = *shell == "bash" ? bash_script(levels) : zsh_script(levels);
        if (std::fwrite(script.data(), 1, script.size(), stdout) != script.size() || std::fflush(stdout) != 0) {
            result.exit_code = report_error("completion", "cannot write the script to standard output");
            return;
        }
        result.exit_code = kExitOk;
    });
}

}  // namespace easecam::host
