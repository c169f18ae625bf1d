#!/bin/bash
# The format check: every tracked .h and .cpp file is exactly what clang-format makes of it under
# the repository's .clang-format (Debian's clang-format 14; other versions format differently).
# It lists the files that differ and fails. `git ls-files -z '*.h' '*.cpp' | xargs -0 clang-format -i`
# formats them.
#
# First it checks itself: in a scratch repository with the same .clang-format, a badly formatted
# file must be found and a formatted one must not, so a broken check cannot pass.
set -euo pipefail

# 0 until the commit that formats the whole tree, which sets it to 1; while 0 the check reports
# the files that differ but does not fail.
enforced=1

root=${UNIPLANNER_SOURCE_DIR:-$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)}
clang_format=${CLANG_FORMAT:-clang-format}

fail() { echo "format_test: $*" >&2; exit 1; }

command -v "$clang_format" >/dev/null || fail "$clang_format not found (Debian: apt-get install clang-format)"
version=$("$clang_format" --version)
[[ $version == *"version 14."* ]] || fail "needs clang-format 14, found: $version"
[ -f "$root/.clang-format" ] || fail "$root/.clang-format is missing"

# The tracked .h/.cpp files of the git tree $1 that clang-format would change, one per line.
unformatted() {
  (cd "$1" && git ls-files -z -- '*.h' '*.cpp' |
     { xargs -0 -r -n 40 "$clang_format" --style=file --dry-run 2>&1 || true; } |
     sed -n 's/^\(.*\):[0-9]*:[0-9]*: warning: code should be clang-formatted.*/\1/p' | sort -u)
}

scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
git -C "$scratch" init -q
cp "$root/.clang-format" "$scratch/"
printf '#include <vector>\nint  f( std::vector<int>&v ){return v.size ();}\n' > "$scratch/bad.cpp"
printf 'int g(int x) { return x + 1; }\n' | "$clang_format" --style=file --assume-filename="$scratch/good.h" > "$scratch/good.h"
git -C "$scratch" add .clang-format bad.cpp good.h
found=$(unformatted "$scratch")
[ "$found" = "bad.cpp" ] || fail "the check is broken: in a scratch tree it found '${found}' instead of 'bad.cpp'"

differing=$(unformatted "$root")
count=$(printf '%s' "$differing" | grep -c . || true)
total=$(git -C "$root" ls-files -- '*.h' '*.cpp' | wc -l)
if [ "$count" -eq 0 ]; then
  echo "format_test: all $total .h/.cpp files are formatted"
  exit 0
fi
printf '%s\n' "$differing" | sed 's/^/  not formatted: /'
if [ "$enforced" -eq 1 ]; then
  fail "$count of $total files differ from clang-format's output"
fi
echo "format_test: $count of $total files differ from clang-format's output (not enforced until the tree is formatted)"
