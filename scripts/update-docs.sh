#!/usr/bin/env bash
# Regenerates the generated parts of docs/ from the built CLI:
# the field reference in docs/configuration.md (between the schema markers), the README's
# first result (between the demo markers) from docs/results/demo.db, and the results page
# docs/results.md from its database docs/results/status.db.
# A test (docs_integration_test) fails when they are stale.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cli=${CLBENCH_CLI:-$here/build/bin/clbench}
doc=$here/docs/configuration.md
schema=$("$cli" config schema)
python3 - "$doc" "$schema" <<'PY'
import sys
path, schema = sys.argv[1], sys.argv[2]
text = open(path).read()
begin, end = "<!-- schema:begin -->\n", "<!-- schema:end -->"
a, b = text.index(begin) + len(begin), text.index(end)
open(path, "w").write(text[:a] + schema.rstrip("\n") + "\n" + text[b:])
PY
echo "updated $doc"
# the README's first result: the main job's table from its committed database
demo=$("$cli" sweep report "$here/docs/results/demo.db" --compare paper --rows-run-only)
python3 - "$here/README.md" "$demo" <<'PY'
import sys
path, table = sys.argv[1], sys.argv[2]
text = open(path).read()
begin, end = "<!-- demo:begin -->\n", "<!-- demo:end -->"
a, b = text.index(begin) + len(begin), text.index(end)
open(path, "w").write(text[:a] + table.rstrip("\n") + "\n\n" + text[b:])
PY
echo "updated $here/README.md"
# an experiment's tables beside its database: docs/results/NAME.md from NAME.db
for db in "$here"/docs/results/*.db; do
  md=${db%.db}.md
  [[ -f $md ]] || continue
  "$cli" sweep report "$db" --out "$md" >/dev/null
  echo "updated $md"
done
# the page names the database and itself as this command does: run it from the top folder
(cd "$here" && "$cli" report docs/results/status.db --format page --out docs/results.md)
