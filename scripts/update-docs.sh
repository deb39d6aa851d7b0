#!/usr/bin/env bash
# Regenerates the generated parts of docs/ from the built CLI:
# the field reference in docs/configuration.md (between the schema markers), the README's
# first result (between the demo markers) from docs/results/demo.db, and the results page
# docs/results.md from its database docs/results/status.db.
# A test (docs_integration_test) fails when they are stale.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cli=${CLBENCH_CLI:-$here/build/bin/clbench}
# between FILE MARKER: puts stdin, as it is, between FILE's "<!-- MARKER:begin -->" line
# and its "<!-- MARKER:end -->"
between() {
  python3 -c '
import sys
path, marker = sys.argv[1], sys.argv[2]
text, new = open(path).read(), sys.stdin.read()
begin, end = "<!-- %s:begin -->\n" % marker, "<!-- %s:end -->" % marker
a, b = text.index(begin) + len(begin), text.index(end)
open(path, "w").write(text[:a] + new + text[b:])
' "$1" "$2"
  echo "updated $1"
}
"$cli" config schema | between "$here/docs/configuration.md" schema
# the README's first result: the main job's table from its committed database
"$cli" sweep report "$here/docs/results/demo.db" --compare paper --rows-run-only |
  between "$here/README.md" demo
# an experiment's tables beside its database: docs/results/NAME.md from NAME.db
for db in "$here"/docs/results/*.db; do
  md=${db%.db}.md
  [[ -f $md ]] || continue
  "$cli" sweep report "$db" --out "$md" >/dev/null
  echo "updated $md"
done
# the page names the database and itself as this command does: run it from the top folder
(cd "$here" && "$cli" report docs/results/status.db --format page --out docs/results.md)
