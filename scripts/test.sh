#!/usr/bin/env bash
# Run the whole quadmanip test suite: set up if needed (scripts/setup.sh is
# idempotent and takes seconds when nothing changed), then pytest.
# Extra arguments go to pytest, e.g. scripts/test.sh tests/unit -k fuzzy
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$repo/scripts/setup.sh"
# shellcheck disable=SC1091
source "$repo/scripts/env.sh"
cd "$repo"
set +e
python -m pytest "$@"
status=$?
set -e
case $status in
  0) echo "quadmanip tests: PASSED" ;;
  5) echo "quadmanip tests: FAILED: no tests were collected" >&2; exit 1 ;;
  *) echo "quadmanip tests: FAILED (pytest exit code $status)" >&2 ;;
esac
exit $status
