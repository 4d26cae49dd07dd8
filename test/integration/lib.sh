# Helpers for the integration tests (bash). Each test runs inside its own
# network namespace (netns-run), with FLOE_BIN_DIR and FLOE_SOURCE_DIR set by ctest.
set -euo pipefail
FLOE="${FLOE_BIN_DIR:?}/floe"
SRC="${FLOE_SOURCE_DIR:?}"
WORK="$(mktemp -d /tmp/floe-it.XXXXXX)"
trap 'rm -rf "$WORK"' EXIT

# FLOE_TEST_KEEP=DIR keeps a failed test's work folder (runs, logs) in DIR/<name>.
fail() {
  echo "FAIL: $*" >&2
  if [ -n "${FLOE_TEST_KEEP:-}" ]; then
    mkdir -p "$FLOE_TEST_KEEP" && cp -r "$WORK" "$FLOE_TEST_KEEP/" && echo "kept: $FLOE_TEST_KEEP/$(basename "$WORK")" >&2
  fi
  exit 1
}
note() { echo "-- $*"; }

# json FILE EXPR: evaluate a Python expression on the parsed JSON document `d`.
json() { python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print($2)" "$1"; }

# Waits until FILE exists and contains TEXT (timeout in s, default 30).
wait_for_text() {
  local file=$1 text=$2 timeout=${3:-30} t=0
  while ! grep -q "$text" "$file" 2>/dev/null; do
    sleep 0.1; t=$((t + 1))
    [ $t -lt $((timeout * 10)) ] || fail "timed out waiting for '$text' in $file"
  done
}
