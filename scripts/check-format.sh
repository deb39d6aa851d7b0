#!/usr/bin/env bash
# Is every C++ file of the tree laid out as .clang-format says? (The ctest
# `style.clang_format`.) Prints the files that are not, with clang-format's diff-like
# warnings, and exits 1; exits 0 when all are. Fix a file with `clang-format-14 -i FILE`.
# clang-format's layout changes between versions, so this uses Debian 12's, version 14.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"
tool=$(command -v clang-format-14 || true)
[ -n "$tool" ] || { echo "check-format: clang-format-14 not found (scripts/install-deps.sh installs it)" >&2; exit 1; }
mapfile -t files < <(find apps include src tests docs/examples -name '*.cpp' -o -name '*.hpp' | sort)
bad=0
for f in "${files[@]}"; do
  if ! "$tool" --dry-run --Werror "$f" > /dev/null 2>&1; then
    echo "not formatted: $f"
    bad=1
  fi
done
[ $bad -eq 0 ] && echo "check-format: ${#files[@]} files formatted as .clang-format says"
exit $bad
