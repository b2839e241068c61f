// The shell completion the host package installs (build/host_tool/package/, made by the built
// `easecam completion bash|zsh`): sourced into a real bash (and zsh, if present) with the
// shell's completion variables set as at a <TAB>, and checked against `easecam --help`.
#include <cstdio>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <CppUTest/TestHarness.h>

#include "support/subprocess.h"

namespace {

using easecam::test::run_process;

const std::string kBash = EASECAM_COMPLETION_DIR "/easecam.bash";
const std::string kZsh = EASECAM_COMPLETION_DIR "/_easecam";

std::vector<std::string> lines(const std::string& text) {
    std::vector<std::string> out;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);)
        if (!line.empty()) out.push_back(line);
    return out;
}

// The words bash offers for the command line `line` with the cursor at its end (a trailing
// space completes a new, empty word), as `complete -F` would call the function.
std::vector<std::string> bash_complete(const std::string& line) {
    const std::string script = "source \"$1\" || exit 9\n"
                               "read -r -a COMP_WORDS <<< \"$2\"\n"
                               "[[ $2 == *' ' ]] && COMP_WORDS+=('')\n"
                               "COMP_CWORD=$((${#COMP_WORDS[@]} - 1))\n"
                               "COMP_LINE=$2 COMP_POINT=${#2}\n"
                               "_easecam easecam \"${COMP_WORDS[COMP_CWORD]}\" \"${COMP_WORDS[COMP_CWORD-1]}\"\n"
                               "printf '%s\\n' \"${COMPREPLY[@]}\"\n";
    const auto r = run_process({"/bin/bash", "--norc", "-c", script, "bash", kBash, line}, 30);
    CHECK_EQUAL_TEXT(0, r.exit_code, (line + ": " + r.err).c_str());
    return lines(r.out);
}

// The program's commands as its --help lists them.
std::set<std::string> help_commands() {
    const auto r = run_process({EASECAM_BINARY, "--help"}, 30);
    CHECK_EQUAL(0, r.exit_code);
    std::set<std::string> names;
    bool in_list = false;
    for (const auto& line : lines(r.out)) {
        if (line == "Subcommands:") in_list = true;
        else if (in_list && line.rfind("  ", 0) == 0 && line[2] != ' ') names.insert(line.substr(2, line.find(' ', 2) - 2));
    }
    return names;
}

std::set<std::string> as_set(const std::vector<std::string>& words) { return {words.begin(), words.end()}; }

}  // namespace

TEST_GROUP(Completion){};

TEST(Completion, BashRegistersTheFunctionForEasecam) {
    const auto r = run_process({"/bin/bash", "--norc", "-c", "source \"$1\" && complete -p easecam", "bash", kBash}, 30);
    CHECK_EQUAL_TEXT(0, r.exit_code, r.err.c_str());
    STRCMP_EQUAL("complete -o default -F _easecam easecam\n", r.out.c_str());
}

TEST(Completion, BashCompletesACommandFromItsStart) {
    const auto words = bash_complete("easecam ext");
    CHECK_EQUAL(1u, words.size());
    STRCMP_EQUAL("extract", words[0].c_str());
    CHECK(as_set(bash_complete("easecam ex")) == (std::set<std::string>{"extract", "export"}));
    CHECK(as_set(bash_complete("easecam re")) == std::set<std::string>{"record"});
    CHECK(as_set(bash_complete("easecam config ")) == (std::set<std::string>{"get", "set"}));
}

// The list cannot go stale: it is every command --help lists, and no hidden one.
TEST(Completion, BashOffersEveryCommandOfTheHelpAndNoHiddenOne) {
    const auto commands = help_commands();
    CHECK(commands.size() >= 10);
    const auto offered = as_set(bash_complete("easecam "));
    CHECK(offered == commands);
    CHECK(offered.count("completion") == 0);
    CHECK(bash_complete("easecam completion").empty());
}

TEST(Completion, BashCompletesOptionsAndTheirChoices) {
    CHECK(as_set(bash_complete("easecam extract --fl")) == std::set<std::string>{"--flow"});
    CHECK(as_set(bash_complete("easecam curve take --retime ")) == (std::set<std::string>{"resample", "pad-start", "pad-end"}));
    CHECK(as_set(bash_complete("easecam record ")) == (std::set<std::string>{"start", "stop"}));
    CHECK(as_set(bash_complete("easecam config get --js")) == std::set<std::string>{"--json"});
    const auto top = as_set(bash_complete("easecam --"));
    CHECK(top.count("--help") == 1 && top.count("--version") == 1);
    // A value (here a file name) is left to bash's own file completion: no option offered.
    CHECK(bash_complete("easecam extract --output ").empty());
    CHECK(bash_complete("easecam extract ").empty());
}

// zsh's completion builtins only exist inside a completion widget: stand-ins print what the
// script hands them, with `words` and CURRENT set as zsh sets them.
TEST(Completion, ZshOffersCommandsOptionsAndChoices) {
    if (run_process({"/bin/sh", "-c", "command -v zsh"}, 10).exit_code != 0) {
        std::printf("\nSKIPPED: zsh missing (scripts/install-deps.sh --with-package)\n");
        return;
    }
    const std::string script = "_describe() { print -l -- ${(P)4}; }\n"
                               "compadd() { [[ $1 == -- ]] && shift; print -l -- \"$@\"; }\n"
                               "_files() { print -- FILES; }\n"
                               "words=(${(z)1}); [[ $1 == *' ' ]] && words+=('')\n"
                               "CURRENT=${#words}\n"
                               "PREFIX=${words[CURRENT]}\n"
                               "source $2\n";
    auto zsh = [&](const std::string& line) {
        const auto r = run_process({"/usr/bin/env", "zsh", "-f", "-c", script, "zsh", line, kZsh}, 30);
        CHECK_EQUAL_TEXT(0, r.exit_code, (line + ": " + r.err).c_str());
        return r.out;
    };
    const std::string top = zsh("easecam ");
    CHECK_TEXT(top.find("extract:Analyse") != std::string::npos, top.c_str());
    CHECK(top.find("completion:") == std::string::npos);
    CHECK(zsh("easecam extract --fl").find("--flow:") != std::string::npos);
    STRCMP_EQUAL("resample\npad-start\npad-end\n", zsh("easecam curve take --retime ").c_str());
    CHECK(zsh("easecam config ").find("get:Print every key") != std::string::npos);
    STRCMP_EQUAL("FILES\n", zsh("easecam extract ").c_str());
}

TEST(Completion, BashScriptPassesShellcheck) {
    if (run_process({"/bin/sh", "-c", "command -v shellcheck"}, 10).exit_code != 0) {
        std::printf("\nSKIPPED: shellcheck missing (scripts/install-deps.sh --with-board)\n");
        return;
    }
    const auto r = run_process({"/usr/bin/env", "shellcheck", "-s", "bash", kBash}, 60);
    CHECK_EQUAL_TEXT(0, r.exit_code, r.out.c_str());
}
