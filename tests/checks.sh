# checks.sh -- the pass/fail counters of the shell tests, sourced by them:
# `ok` counts a check that held, `bad WHAT` one that failed (printed at once
# and kept in $failures); a test ends by printing "$checks checks, $failed failed".
checks=0
failed=0
failures=""
ok() { checks=$((checks + 1)); }
bad() {
  checks=$((checks + 1))
  failed=$((failed + 1))
  failures="$failures
  - $1"
  echo "FAIL: $1"
}
