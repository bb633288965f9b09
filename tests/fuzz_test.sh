#!/bin/sh
# tests/fuzz_test.sh -- a short libFuzzer run of the preset/recording reader
# and the checkpoint reader (20,000 executions each) as part of make test;
# `make fuzz` runs 1e6 each. Skipped (77) when clang's fuzzer runtime cannot be had.
set -u
cd "$(dirname "$0")/.." || exit 2
# clang and its fuzzer runtime (installed by .ci/install-deps when missing and root)
sh .ci/install-deps clang >/dev/null 2>&1 || { echo "clang or its fuzzer runtime missing: skipped"; exit 77; }
BUILD=${BUILD:-build} FUZZ_RUNS=${FUZZ_SHORT_RUNS:-20000} sh tests/fuzz/run.sh
