#!/usr/bin/env bash
# The CI's emulator check: run.sh on fewer samples (a few seconds per variant), same failures.
#   check.sh <cross-build-dir> <out-dir> [broad.csv]
here=$(cd "$(dirname "$0")" && pwd)
MICROKF_CM0_STEP_SAMPLES=${MICROKF_CM0_STEP_SAMPLES:-600} \
MICROKF_CM0_FIL_SAMPLES=${MICROKF_CM0_FIL_SAMPLES:-60} \
  exec bash "$here/run.sh" "$@"
