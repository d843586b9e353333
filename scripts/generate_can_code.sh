#!/usr/bin/env bash
# Regenerates the frames' C code from the bus contract (config/valvetrain_hil.dbc) with the
# pinned cantools (scripts/requirements-test.txt, in .venv): src/can/generated/. Commit the
# result; test/python/test_can_code.py fails while the committed code is stale.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
python=${VT_PYTHON:-$here/.venv/bin/python}
"$python" -m cantools generate_c_source --use-round --database-name valvetrain_hil \
  -o "$here/src/can/generated" "$here/config/valvetrain_hil.dbc"
echo "generated src/can/generated/valvetrain_hil.{c,h} from config/valvetrain_hil.dbc"
