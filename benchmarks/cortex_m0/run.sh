#!/usr/bin/env bash
# Emulated Cortex-M0+ benchmark of the cross-built firmware (see README.md here):
#   run.sh <cross-build-dir> <out-dir> [broad.csv]
# Runs, on the ELFs of the cross build (preset cortex-m0plus):
#   1. the heap guard proof (examples/stm32l053/check_heap_guard.sh),
#   2. single-operation costs (microkf_cm0_ops.elf)              -> ops.{csv,json,md}
#   3. every firmware variant's filter step on recorded BROAD samples at 26 Hz, checked bit for
#      bit against the host build of the same variant           -> steps.{csv,json,md}
#   4. firmware in the loop: each whole image from reset, IMU and UART emulated, its UART text
#      compared with the host build                              -> fil.csv, uart_<variant>.txt
#   5. the report                                                 -> cortex_m0_benchmark.md
# Exits non-zero on any failure: an emulation error, a host mismatch, non-deterministic counts,
# a forbidden symbol, or an unmet goal (cycles, flash, RAM) of a gated variant:
# MICROKF_CM0_GATED_VARIANTS (default fast_ekf_q16_16,fast_ekf_float, the variants that meet
# them; empty: none), or every tilt variant with MICROKF_CM0_GATE_GOALS=1.
#
# Environment: MICROKF_CM0_STEP_SAMPLES (default 2600 = 100 s at 26 Hz, all checked against the
# host), MICROKF_CM0_MEASURED (default 32: samples spread over them whose cycles are counted),
# MICROKF_CM0_FIL_SAMPLES (default 78 = 3 s, firmware in the loop counts every instruction),
# MICROKF_CM0_PYTHON (default /usr/bin/python3: Debian's unicorn/capstone/elftools), CXX.
set -euo pipefail
build_dir=$(cd "${1:?usage: run.sh <cross-build-dir> <out-dir> [broad.csv]}" && pwd)
out_dir=${2:?usage: run.sh <cross-build-dir> <out-dir> [broad.csv]}
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
python=${MICROKF_CM0_PYTHON:-/usr/bin/python3}
step_samples=${MICROKF_CM0_STEP_SAMPLES:-2600}
fil_samples=${MICROKF_CM0_FIL_SAMPLES:-78}
measured=${MICROKF_CM0_MEASURED:-32}
mkdir -p "$out_dir"
out_dir=$(cd "$out_dir" && pwd)

if ! "$python" -c 'import unicorn, capstone, elftools' 2>/dev/null; then
  echo "FAIL: $python lacks unicorn/capstone/elftools (Debian: python3-unicorn python3-capstone python3-pyelftools)"
  exit 1
fi

csv=${3:-}
if [ -z "$csv" ]; then
  for candidate in "$root"/examples/tilt/data/02_undisturbed_slow_rotation_B*.csv; do
    [ -f "$candidate" ] && csv=$candidate && break
  done
fi
status=0
echo "== heap guard"
bash "$root/examples/stm32l053/check_heap_guard.sh" "$build_dir" || status=1

have_data=1
if [ -z "$csv" ] || [ ! -f "$csv" ]; then
  if [ "${MICROKF_CM0_ALLOW_NO_DATA:-0}" = 1 ]; then
    echo "SKIP: no BROAD recording (examples/tilt/data/02_*.csv or a path as third argument):"
    echo "      filter steps and firmware in the loop not run; single operations only"
    have_data=0
  else
    echo "FAIL: no BROAD recording (examples/tilt/data/02_*.csv or a path as third argument)"
    exit 1
  fi
fi


samples="$out_dir/samples_26hz.csv"
ops_samples=()
if [ $have_data = 1 ]; then
  "$python" "$here/bench.py" samples "$csv" --out "$samples" --duration 100
  ops_samples=(--samples "$samples")  # trigonometry also at the recording's angles
fi

ops_elf=$(find "$build_dir" -name microkf_cm0_ops.elf | head -n 1)
if [ -n "$ops_elf" ]; then
  echo "== single operations ($(basename "$ops_elf"))"
  "$python" "$here/bench.py" ops "$ops_elf" --out "$out_dir" "${ops_samples[@]}" || status=1
else
  echo "FAIL: microkf_cm0_ops.elf not built"
  status=1
fi

if [ $have_data = 0 ]; then
  "$python" "$here/bench.py" report "$out_dir" > "$out_dir/cortex_m0_benchmark.md" || status=1
  exit $status
fi
mapfile -t variants < <(find "$build_dir" -name 'microkf_stm32l053_*.elf' | sort)
if [ ${#variants[@]} -eq 0 ]; then
  echo "FAIL: no firmware variants under $build_dir"
  exit 1
fi
echo "== filter step per variant (${#variants[@]} variants, $step_samples samples)"
"$python" "$here/bench.py" step "${variants[@]}" --samples "$samples" --out "$out_dir" \
  --host-dir "$out_dir/host" --max-samples "$step_samples" --measured "$measured" || status=1
echo "== firmware in the loop ($fil_samples samples)"
"$python" "$here/bench.py" fil "${variants[@]}" --samples "$samples" --out "$out_dir" \
  --host-dir "$out_dir/host" --max-samples "$fil_samples" || status=1
"$python" "$here/bench.py" report "$out_dir" > "$out_dir/cortex_m0_benchmark.md" || status=1
gated=${MICROKF_CM0_GATED_VARIANTS-fast_ekf_q16_16,fast_ekf_float}
if [ "${MICROKF_CM0_GATE_GOALS:-0}" = 1 ]; then
  "$python" "$here/bench.py" goals "$out_dir" || status=1
elif [ -n "$gated" ]; then
  "$python" "$here/bench.py" goals "$out_dir" --variants "$gated" || status=1
fi
echo "results in $out_dir"
exit $status
