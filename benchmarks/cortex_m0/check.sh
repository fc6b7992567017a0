#!/usr/bin/env bash
# The CI's emulator check: run.sh on fewer samples (a few seconds per variant), same failures.
#   check.sh <cross-build-dir> <out-dir> [broad.csv]
here=$(cd "$(dirname "$0")" && pwd)
MICROKF_CM0_STEP_SAMPLES=${MICROKF_CM0_STEP_SAMPLES:-520} \
MICROKF_CM0_MEASURED=${MICROKF_CM0_MEASURED:-8} \
MICROKF_CM0_FIL_SAMPLES=${MICROKF_CM0_FIL_SAMPLES:-26} \
MICROKF_CM0_ALLOW_NO_DATA=${MICROKF_CM0_ALLOW_NO_DATA:-1} \
  exec bash "$here/run.sh" "$@"
