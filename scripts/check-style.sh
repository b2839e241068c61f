#!/usr/bin/env bash
# The layout rules every C++ file of the tree keeps (docs/coding-style.md), checked mechanically:
# at most MAX_COLUMNS characters a line, no tab, no trailing white space, LF line ends, a newline
# at the end, and "#pragma once" in every header. ctest runs it (test style_check, label style).
# Usage: scripts/check-style.sh            every tracked .cpp, .h and .c file
#        scripts/check-style.sh FILE...    the given files only (tests/style/ uses this)
# Prints FILE:LINE: what is wrong for each breach; exit status 1 if there is any.
set -euo pipefail
# The longest line the tree had when the check came in; lower it only with the lines it catches.
max_columns=228
if [ "$#" -gt 0 ]; then
  files=("$@")
elif cd "$(dirname "$0")/.." && git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files '*.cpp' '*.h' '*.c')
else  # a source tarball: no git
  mapfile -t files < <(find algo common firmware hal host_tool tests \( -name '*.cpp' -o -name '*.h' -o -name '*.c' \) | sort)
fi
# Perl is in every Debian system (perl-base is essential); it counts characters, not bytes.
exec perl -e '
  my $max = shift;
  my ($bad, $count) = (0, 0);
  sub breach { print "$_[0]:$_[1]: $_[2]\n"; $bad++ }
  for my $f (@ARGV) {
    $count++;
    open(my $h, "<:encoding(UTF-8)", $f) or do { breach($f, 0, "cannot be read: $!"); next };
    local $/;
    my $text = <$h> // "";
    close $h;
    breach($f, 0, "has no newline at the end") if length($text) && substr($text, -1) ne "\n";
    breach($f, 0, "is a header without #pragma once") if $f =~ /\.h$/ && $text !~ /^#pragma once$/m;
    my @lines = split /\n/, $text, -1;
    pop @lines if @lines && $lines[-1] eq "";
    for my $i (0 .. $#lines) {
      my $l = $lines[$i];
      my $n = $i + 1;
      breach($f, $n, "carriage return (use LF line ends)") if $l =~ /\r/;
      breach($f, $n, "tab character (indent with spaces)") if $l =~ /\t/;
      breach($f, $n, "trailing white space") if $l =~ /[ \t\r]+$/;
      breach($f, $n, length($l) . " columns, more than $max") if length($l) > $max;
    }
  }
  print "check-style: $count files, " . ($bad ? "$bad breaches\n" : "every rule kept\n");
  exit($bad ? 1 : 0);
' "$max_columns" "${files[@]}"
