#!/usr/bin/env bash
# Writes the man pages of the built host tool with Debian's help2man: easecam.1.gz, and
# easecam-<command>.1.gz for every command its --help lists (config's get and set as
# easecam-config-get.1.gz, ...), so a new command gets its page without an edit here.
# Usage: easecam-manpages.sh EASECAM_BINARY OUTPUT_DIR VERSION        (cmake/EasecamHostPackage.cmake)
set -euo pipefail
if [ $# -ne 3 ]; then
    echo "usage: easecam-manpages.sh EASECAM_BINARY OUTPUT_DIR VERSION" >&2
    exit 2
fi
bin=$1 out=$2 version=$3
command -v help2man >/dev/null || { echo "easecam-manpages: help2man missing (scripts/install-deps.sh --with-package)" >&2; exit 1; }
work=$(mktemp -d "${TMPDIR:-/tmp}/easecam-man.XXXXXX")
trap 'rm -rf "$work"' EXIT

# "name<TAB>description" for each line of the Subcommands: section of `easecam WORDS --help`.
subcommands() {
    "$bin" "$@" --help | awk '/^Subcommands:/ { on = 1; next }
        on && /^$/ { exit }
        on && /^  [a-z]/ { name = $1; sub(/^  [^ ]+ +/, ""); print name "\t" $0 }'
}

# One page. help2man runs a wrapper named as the page (easecam-config-get) so NAME and the
# title are the command's; exec -a keeps the usage line at "easecam ...", not the build path.
page() {  # page NAME DESCRIPTION SEE_ALSO WORDS...
    local name=$1 description=$2 see_also=$3
    shift 3
    printf '#!/bin/bash\nexec -a easecam "%s" %s "$@"\n' "$bin" "$*" > "$work/$name"
    chmod +x "$work/$name"
    printf '[SEE ALSO]\n%s\n' "$see_also" > "$work/$name.h2m"
    help2man --no-info --no-discard-stderr --section=1 --version-string="$version" \
        --name="$description" --include="$work/$name.h2m" --output="$work/$name.1" "$work/$name"
    gzip -9n < "$work/$name.1" > "$work/pages/$name.1.gz"
}

mkdir -p "$work/pages"
all=()
walk() {  # walk PAGE_PREFIX WORDS...: pages for every command below WORDS
    local prefix=$1 name description
    shift
    while IFS=$'\t' read -r name description; do
        all+=("$prefix-$name")
        page "$prefix-$name" "$description" ".BR easecam (1)" "$@" "$name"
        walk "$prefix-$name" "$@" "$name"
    done < <(subcommands "$@")
}
walk easecam
[ ${#all[@]} -gt 0 ] || { echo "easecam-manpages: no commands found in '$bin --help'" >&2; exit 1; }
see_also=""
for name in "${all[@]}"; do see_also+=".BR $name (1)"$'\n'; done
# The program's own line, "easecam: what it does", names the main page.
page easecam "$("$bin" --help | sed -n '1s/^easecam: //p')" "$see_also"

# Replace the pages, not the folder: a command that went away takes its page with it, and
# nothing but pages is ever removed.
mkdir -p "$out"
rm -f "$out"/*.1.gz
mv "$work"/pages/*.1.gz "$out"/
echo "easecam-manpages: $((${#all[@]} + 1)) pages in $out"
