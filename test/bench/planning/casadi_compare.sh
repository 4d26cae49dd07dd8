#!/usr/bin/env bash
# floe against CasADi 3.8 + IPOPT on the same problem files (casadi_compare.py).
# Makes its own virtual environment with CasADi from PyPI on first use
# (FLOE_CASADI_VENV, default build/casadi-venv); by hand only, not in
# scripts/setup or CI. Arguments go to casadi_compare.py, e.g.
#   test/bench/planning/casadi_compare.sh --rounds 5 --load 1 test/data/shared/reference/planning/instances/*.json
set -euo pipefail
cd "$(dirname "$0")/../../.."
venv=${FLOE_CASADI_VENV:-build/casadi-venv}
if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c 'import casadi, numpy' 2>/dev/null; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install -q "casadi>=3.8,<3.9" numpy
fi
exec "$venv/bin/python" test/bench/planning/casadi_compare.py "$@"
