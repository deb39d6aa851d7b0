#!/usr/bin/env bash
# Regenerates the generated parts of docs/ from the built CLI:
# the field reference in docs/configuration.md (between the schema markers), and the
# results page docs/results.md from its database docs/results/status.db.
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
# the page names the database and itself as this command does: run it from the top folder
(cd "$here" && "$cli" report docs/results/status.db --format page --out docs/results.md)
