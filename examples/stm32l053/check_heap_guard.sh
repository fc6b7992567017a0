#!/usr/bin/env bash
# Proves the firmware heap guard works, on a configured cross build directory:
#   check_heap_guard.sh <cross-build-dir>
# 1. Both heap probes (a malloc call) must fail to build: one at link time through --wrap, one
#    (linked without --wrap) through the post-build nm symbol check.
# 2. Every firmware ELF in the build passes the symbol check.
# Exits non-zero if a probe builds or a firmware holds a forbidden symbol.
set -u
build_dir=${1:?usage: check_heap_guard.sh <cross-build-dir>}
script_dir=$(cd "$(dirname "$0")" && pwd)
source_dir=$(cd "$script_dir/../.." && pwd)
status=0

probe() {  # probe <target> <text the failure must show>
  local target=$1 expected=$2 log
  log=$(cmake --build "$build_dir" --target "$target" 2>&1)
  if [ $? -eq 0 ]; then
    echo "FAIL: $target linked although it calls malloc"
    status=1
  elif ! grep -q -- "$expected" <<<"$log"; then
    echo "FAIL: $target failed, but not with the heap guard's message ($expected):"
    tail -n 20 <<<"$log"
    status=1
  else
    echo "ok: $target rejected ($expected)"
  fi
}

probe microkf_heap_probe_wrapped "undefined reference to \`__wrap_malloc'"
probe microkf_heap_probe_nm "forbidden heap/exception symbols"

nm_tool=$(command -v arm-none-eabi-nm || true)
if [ -z "$nm_tool" ]; then
  echo "FAIL: arm-none-eabi-nm not found"
  exit 1
fi
found=0
while IFS= read -r elf; do
  found=1
  if cmake -DMICROKF_NM="$nm_tool" -DMICROKF_ELF="$elf" \
      -P "$source_dir/cmake/microkfFirmware.cmake" >/dev/null 2>&1; then
    echo "ok: $(basename "$elf") has no heap or exception symbols"
  else
    echo "FAIL: $(basename "$elf") holds forbidden symbols"
    status=1
  fi
done < <(find "$build_dir" -name 'microkf_stm32l053_*.elf' -o -name 'microkf_cm0_*.elf' | sort)
if [ $found -eq 0 ]; then
  echo "FAIL: no firmware ELF under $build_dir (build it first)"
  status=1
fi
exit $status
