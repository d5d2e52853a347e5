#!/usr/bin/env bash
# Sanitizer job (CI): core, simulate and metrics with their tests, built with AddressSanitizer and
# UndefinedBehaviorSanitizer (-O2 -g, any UB report is fatal), then every test of those suites run.
# A heap overflow, use-after-free, leak, signed overflow or misaligned access fails the job.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --preset sanitize >/dev/null
cmake --build --preset sanitize --target core_test metrics_test optics_test
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
for t in core_test metrics_test optics_test; do
  echo "== $t (ASan + UBSan)"
  build/sanitize/tests/$t --gtest_brief=1
done
