#!/usr/bin/python3
"""Emulated Cortex-M0+ benchmark of the microkf firmware (run with Debian's /usr/bin/python3,
which has python3-unicorn, python3-capstone and python3-pyelftools).

  bench.py ops  <ops.elf> --out DIR
      cycles of single operations (soft float, newlib libm, microkf fixed point)
  bench.py step <variant.elf>... --samples S.csv --out DIR [--host-dir D] [--measure-every K]
      the firmware's filter step called on every recorded sample; instructions, estimated
      cycles, stack, sizes; raw filter state compared with the host build, bit for bit
  bench.py fil  <variant.elf>... --samples S.csv --out DIR [--host-dir D]
      firmware in the loop: the unchanged image from reset, IMU on I2C and USART2 emulated;
      its UART text compared with the host build
  bench.py samples <broad.csv> --out S.csv [--duration SEC] [--gyro-bias-dps B]
      recorded BROAD data converted to the IMU's raw LSB at 26 Hz

Cycles are "estimated cycles (M0+ timing table)" at 0 wait states, with a 1-wait-state bound
beside them (see m0emu.py); instruction counts are exact for the emulated code.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import random
import struct
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import imu_samples  # noqa: E402
from devices import Board  # noqa: E402
from m0emu import RAM_BASE, RAM_SIZE, Counts, EmulationError, Firmware, M0Emulator  # noqa: E402

CLOCK_HZ = 32e6
RATE_HZ = 26.0
PAPER_CYCLES = 37760          # Valade et al. 2017: 1.18 ms per step at 32 MHz
GOALS = {                      # issue 7: per-step cycles and flash by scalar; RAM for all
    "q16_16": {"cycles": 1900, "flash": 8 * 1024},
    "float": {"cycles": 7500, "flash": 16 * 1024},
}
RAM_GOAL = 1024
# Fixed point must match the host bit for bit. Float variants call libm (newlib on the target,
# glibc on the host), whose sinf/cosf/atan2f may differ in the last bit; such a difference then
# propagates through the filter. The states must agree within this (float_state_difference):
# 1e-4 rad of angle is 0.006 deg, 50x below the accelerometer's noise; 1e-5 rad/s of bias;
# covariance terms to 1e-4 of their own size.
FLOAT_STATE_TOLERANCE = 1e-4
FLOAT_LINE_TOLERANCE = 2


def f2u(x: float) -> int:
    return struct.unpack("<I", struct.pack("<f", x))[0]


def u2f(u: int) -> float:
    return struct.unpack("<f", struct.pack("<I", u & 0xFFFFFFFF))[0]


def q_raw(x: float, frac_bits: int) -> int:
    raw = int(round(x * (1 << frac_bits)))
    return max(-(1 << 31), min((1 << 31) - 1, raw)) & 0xFFFFFFFF


# --------------------------------------------------------------------------------------------
# Single operations

def _log_uniform(rng, lo, hi):
    import math
    return math.exp(rng.uniform(math.log(lo), math.log(hi)))


def _signed(rng, lo, hi):
    return _log_uniform(rng, lo, hi) * rng.choice((-1.0, 1.0))


def d_words(x: float) -> tuple[int, int]:
    """A double argument as the two 32-bit words AAPCS passes it in (r0 low, r1 high)."""
    u = struct.unpack("<Q", struct.pack("<d", x))[0]
    return u & 0xFFFFFFFF, u >> 32


# Operand ranges of the tilt model's trigonometry, from the model (examples/tilt): the EKF
# evaluates h and its Jacobian at the predicted state, in the frame turned by the predicted
# angle, so their sin/cos operand is exactly 0; the unscented update evaluates h at sigma points
# theta' - theta_c = +-sqrt(3 P_theta) (kappa = 1, n = 2), at most sqrt(3) times the angle's
# variance ceiling max_angle_state_sigma = 5 deg (tilt_params.hpp): 0.151 rad, inside newlib's
# |x| <= pi/4 branch, where sinf/cosf skip the range reduction; the smallest end (1e-3 rad) is
# far above the 2^-27 below which they return at once.
SPREAD_RAD = (1e-3, math.sqrt(3.0) * 5.0 * math.pi / 180.0)
TILT_MAX_ANGLE_SIGMA = 5.0 * math.pi / 180.0   # TiltParams::max_angle_sigma (rad)
Q16_ANGLE_UNIT = 2.0 ** -11                    # TiltUnits<q16_16>: rad per stored angle unit


def recording_operands(samples_path: str | None, count: int = 64):
    """(acc_y, acc_z) in m/s^2 and the accelerometer angle atan2(acc_y, acc_z) of `count`
    samples spread evenly over the recording: the operands of the KF's atan2 (the accelerometer
    itself) and of the frame rotation's sin/cos (the predicted angle, which the accelerometer
    angle anchors). Raw LSB times the LSM6DS3 scale; the calibration offsets (a few mg) are left
    out, they move the angle by well under a degree."""
    if not samples_path:
        return None
    rows = imu_samples.read(samples_path)[1:]
    g_per_lsb = 0.122e-3
    picks = [rows[(k * (len(rows) - 1)) // max(count - 1, 1)] for k in range(count)]
    out = []
    for raw in picks:
        ay, az = raw[4] * g_per_lsb * 9.80665, raw[5] * g_per_lsb * 9.80665
        out.append((ay, az, math.atan2(ay, az)))
    return out


def op_table(recording=None):
    """(scalar, operation, symbol, operand generator, profile class). Operands are drawn from a
    fixed-seed generator so that every run measures the same inputs; `recording` (see
    recording_operands) adds the trigonometry at the recording's own angles."""
    F16, F31 = 16, 31
    at = iter(())

    def from_recording(field):
        nonlocal at

        def gen(r):
            nonlocal at
            try:
                row = next(at)
            except StopIteration:
                at = iter(recording)
                row = next(at)
            return field(row)
        return gen

    def spread(r):
        return _log_uniform(r, *SPREAD_RAD) * r.choice((-1.0, 1.0))
    table = [
        ("float", "add", "cm0_op_fadd", lambda r: (f2u(_signed(r, 1e-2, 1e2)), f2u(_signed(r, 1e-2, 1e2))), "add"),
        ("float", "sub", "cm0_op_fsub", lambda r: (f2u(_signed(r, 1e-2, 1e2)), f2u(_signed(r, 1e-2, 1e2))), None),
        ("float", "mul", "cm0_op_fmul", lambda r: (f2u(_signed(r, 1e-2, 1e2)), f2u(_signed(r, 1e-2, 1e2))), "mul"),
        ("float", "div", "cm0_op_fdiv", lambda r: (f2u(_signed(r, 1e-2, 1e2)), f2u(_signed(r, 1e-2, 1e2))), "div"),
        ("float", "compare", "cm0_op_fcmp", lambda r: (f2u(_signed(r, 1e-2, 1e2)), f2u(_signed(r, 1e-2, 1e2))), None),
        ("float", "int_to_float", "cm0_op_i2f", lambda r: (r.randint(-10**6, 10**6) & 0xFFFFFFFF, 0), None),
        ("float", "float_to_int", "cm0_op_f2i", lambda r: (f2u(_signed(r, 1e-1, 1e4)), 0), None),
        ("float", "sqrt", "cm0_op_sqrtf", lambda r: (f2u(_log_uniform(r, 1e-3, 1e3)), 0), "sqrt"),
        ("float", "sin", "cm0_op_sinf", lambda r: (f2u(r.uniform(-math.pi, math.pi)), 0), None),
        ("float", "cos", "cm0_op_cosf", lambda r: (f2u(r.uniform(-math.pi, math.pi)), 0), None),
        ("float", "atan2", "cm0_op_atan2f", lambda r: (f2u(r.uniform(-1, 1)), f2u(r.uniform(-1, 1))), None),
        ("float", "sin_at_zero", "cm0_op_sinf", lambda r: (f2u(0.0), 0), None),
        ("float", "cos_at_zero", "cm0_op_cosf", lambda r: (f2u(0.0), 0), None),
        ("float", "sin_spread", "cm0_op_sinf", lambda r: (f2u(spread(r)), 0), None),
        ("float", "cos_spread", "cm0_op_cosf", lambda r: (f2u(spread(r)), 0), None),
        ("float", "dsquare_to_float", "cm0_op_dsquare_to_float", lambda r: d_words(TILT_MAX_ANGLE_SIGMA), None),
        ("float", "pi_over_to_float", "cm0_op_pi_over_to_float", lambda r: d_words(1.0), None),
        ("float", "double_to_float", "cm0_op_d2f", lambda r: d_words(1.0), None),
        ("float", "float_to_int64", "cm0_op_f2l", lambda r: (f2u(_log_uniform(r, 1.0, 1e6)), 0), None),
        ("q16_16", "add", "cm0_op_q16_add", lambda r: (q_raw(r.uniform(-100, 100), F16), q_raw(r.uniform(-100, 100), F16)), "add"),
        ("q16_16", "mul", "cm0_op_q16_mul", lambda r: (q_raw(r.uniform(-100, 100), F16), q_raw(r.uniform(-100, 100), F16)), "mul"),
        ("q16_16", "div", "cm0_op_q16_div", lambda r: (q_raw(r.uniform(-100, 100), F16), q_raw(_signed(r, 0.5, 100), F16)), "div"),
        ("q16_16", "sqrt", "cm0_op_q16_sqrt", lambda r: (q_raw(r.uniform(0, 1000), F16), 0), "sqrt"),
        ("q16_16", "reciprocal", "cm0_op_q16_reciprocal", lambda r: (q_raw(_signed(r, 0.5, 100), F16), 0), None),
        ("q16_16", "sin", "cm0_op_q16_sin", lambda r: (q_raw(r.uniform(-math.pi, math.pi), F16), 0), None),
        ("q16_16", "atan2", "cm0_op_q16_atan2", lambda r: (q_raw(r.uniform(-10, 10), F16), q_raw(r.uniform(-10, 10), F16)), None),
        ("q16_16", "from_float", "cm0_op_q16_from_float", lambda r: (f2u(_signed(r, 1e-2, 1e3)), 0), None),
        ("q16_16", "from_double", "cm0_op_q16_from_double", lambda r: d_words(Q16_ANGLE_UNIT), None),
        ("q16_16", "pi_over", "cm0_op_q16_pi_over", lambda r: d_words(Q16_ANGLE_UNIT), None),
        ("q1_31", "add", "cm0_op_q31_add", lambda r: (q_raw(r.uniform(-0.5, 0.5), F31), q_raw(r.uniform(-0.5, 0.5), F31)), "add"),
        ("q1_31", "mul", "cm0_op_q31_mul", lambda r: (q_raw(r.uniform(-1, 1), F31), q_raw(r.uniform(-1, 1), F31)), "mul"),
        ("q1_31", "div", "cm0_op_q31_div", lambda r: _q31_div_operands(r), "div"),
        ("q1_31", "sqrt", "cm0_op_q31_sqrt", lambda r: (q_raw(r.uniform(0, 1), F31), 0), "sqrt"),
        ("q1_31", "sin", "cm0_op_q31_sin", lambda r: (q_raw(r.uniform(-1, 1), F31), 0), None),
        ("q1_31", "atan2", "cm0_op_q31_atan2", lambda r: (q_raw(r.uniform(-1, 1), F31), q_raw(r.uniform(-1, 1), F31)), None),
        ("q1_31", "from_float", "cm0_op_q31_from_float", lambda r: (f2u(_signed(r, 1e-4, 0.9)), 0), None),
        ("q1_31", "inverse_power", "cm0_op_q31_inverse_power", lambda r: (4, 0), None),
    ]
    # Products with an exact zero (the structural zeros of F, H, Q, R), and the 2 x 2 product of
    # matrices in RAM beside the fill it needs (ops.cpp: product minus fill = the product).
    table += [
        ("float", "mul_by_zero", "cm0_op_fmul", lambda r: (f2u(_signed(r, 1e-2, 1e2)), f2u(0.0)), None),
        ("float", "add_zero", "cm0_op_fadd", lambda r: (f2u(_signed(r, 1e-2, 1e2)), f2u(0.0)), None),
        ("q16_16", "mat2_fill", "cm0_op_q16_mat2_fill", lambda r: (r.getrandbits(32), r.getrandbits(32)), None),
        ("q16_16", "mat2_product_and_fill", "cm0_op_q16_mat2_product", lambda r: (r.getrandbits(32), r.getrandbits(32)), None),
        ("float", "mat2_fill", "cm0_op_float_mat2_fill", lambda r: (r.getrandbits(32), r.getrandbits(32)), None),
        ("float", "mat2_product_and_fill", "cm0_op_float_mat2_product", lambda r: (r.getrandbits(32), r.getrandbits(32)), None),
    ]
    # The structure-aware tilt step's kernels (tilt_fast_scalar.hpp), with operands of the sizes
    # the step gives them: values and covariances up to 100 (q16_16), unit factors (F'(0,1), sin,
    # cos) in [-1, 1], gains with 24 fraction bits (k0 in [0, 1], k1 up to 1/16).
    table += [
        ("fast_q16_16", "add", "cm0_op_fast_q16_add", lambda r: (q_raw(r.uniform(-100, 100), F16), q_raw(r.uniform(-100, 100), F16)), None),
        ("fast_q16_16", "mul_unit", "cm0_op_fast_q16_mul_unit", lambda r: (q_raw(r.uniform(-100, 100), F16), q_raw(r.uniform(-1, 1), F16)), None),
        ("fast_q16_16", "mul_unit_by_fine", "cm0_op_fast_q16_mul_unit_by_fine", lambda r: (q_raw(r.uniform(-1, 1), F16), r.randint(1, 1 << 30)), None),
        ("fast_q16_16", "mul_gain", "cm0_op_fast_q16_mul_gain", lambda r: (q_raw(r.uniform(-100, 100), F16), r.randint(0, 1 << 20)), None),
        ("fast_q16_16", "mul_gain_unit", "cm0_op_fast_q16_mul_gain_unit", lambda r: (q_raw(r.uniform(-100, 100), F16), r.randint(0, 1 << 24)), None),
        ("fast_q16_16", "mul_gain_fine", "cm0_op_fast_q16_mul_gain_fine", lambda r: (q_raw(r.uniform(-100, 100), F16), r.randint(0, 1 << 20)), None),
        ("fast_q16_16", "release", "cm0_op_fast_q16_release", lambda r: (r.randint(1 << 16, 1 << 24), 1 << 20), None),
        ("fast_q16_16", "gains", "cm0_op_fast_q16_gains", lambda r: (r.randint(1, 1 << 22), r.randint(1, 1 << 20)), None),
        ("float", "isfinite", "cm0_op_isfinite", lambda r: (f2u(_signed(r, 1e-2, 1e2)), 0), None),
    ]
    if recording:
        table += [
            ("fast_q16_16", "sin_cos_recording", "cm0_op_fast_q16_sin_cos", from_recording(lambda x: (q_raw(x[2] * 2048.0, F16), 0)), None),
            ("float", "fast_sin_cos_recording", "cm0_op_fast_float_sin_cos", from_recording(lambda x: (f2u(x[2]), 0)), None),
            ("float", "sin_recording", "cm0_op_sinf", from_recording(lambda x: (f2u(x[2]), 0)), None),
            ("float", "cos_recording", "cm0_op_cosf", from_recording(lambda x: (f2u(x[2]), 0)), None),
            ("float", "atan2_recording", "cm0_op_atan2f", from_recording(lambda x: (f2u(x[0]), f2u(x[1]))), None),
        ]
    return table


def _q31_div_operands(rng):
    b = _signed(rng, 0.05, 0.99)
    a = rng.uniform(-1, 1) * abs(b) * 0.99      # |a| < |b| so the quotient fits in [-1, 1)
    return q_raw(a, 31), q_raw(b, 31)


def _float_reference(op, a, b):
    """Correctly rounded float32 result of the basic IEEE operations (numpy on the host), to
    check that the emulated calls compute what they claim; None where there is no exact one."""
    import numpy as np
    x = np.frombuffer(struct.pack("<I", a), dtype=np.float32)[0]
    y = np.frombuffer(struct.pack("<I", b), dtype=np.float32)[0]
    with np.errstate(all="ignore"):
        r = {"add": x + y, "sub": x - y, "mul": x * y, "div": x / y,
             "sqrt": np.sqrt(x)}.get(op)
    if r is None:
        return None
    return struct.unpack("<I", np.float32(r).tobytes())[0]


def run_ops(args):
    fw = Firmware.load(args.elf)
    emu = M0Emulator(fw)
    emu.run_reset("main")
    sp = emu.reg("sp")
    _, nop = emu.call("cm0_op_nop", 1, 2)
    rows = []
    for scalar, op, symbol, gen, profile_class in op_table(recording_operands(args.samples)):
        if symbol not in fw.symbols:
            print(f"  (skipped {scalar} {op}: {symbol} not in the ELF)")
            continue
        rng = random.Random(f"{symbol}-{args.seed}")
        cycles, cycles_1ws, instructions = [], [], []
        for _ in range(args.count):
            a, b = gen(rng)
            emu.uc.reg_write(emu_sp_reg(), sp)
            result, c = emu.call(symbol, a, b)
            if scalar == "float":
                want = _float_reference(op, a, b)
                if want is not None and want != result:
                    raise EmulationError(f"{symbol}({a:#x}, {b:#x}) returned {result:#x}, "
                                         f"IEEE float32 gives {want:#x}")
            net = c - nop
            cycles.append(net.cycles)
            cycles_1ws.append(net.cycles_1ws)
            instructions.append(net.instructions)
        n = len(cycles)
        rows.append({
            "scalar": scalar, "op": op, "symbol": symbol, "samples": n,
            "instructions_mean": round(sum(instructions) / n, 1),
            "cycles_mean": round(sum(cycles) / n, 1), "cycles_min": min(cycles),
            "cycles_max": max(cycles), "cycles_1ws_mean": round(sum(cycles_1ws) / n, 1),
            "profile_class": profile_class,
        })
    os.makedirs(args.out, exist_ok=True)
    write_csv(os.path.join(args.out, "ops.csv"), rows)
    profile = {}
    for r in rows:
        if r["profile_class"]:
            profile.setdefault(r["scalar"], {})[r["profile_class"]] = r["cycles_mean"]
    with open(os.path.join(args.out, "ops.json"), "w") as f:
        json.dump({"target": "STM32L053 (emulated Cortex-M0+)", "clock_hz": CLOCK_HZ,
                   "units": "estimated cycles per call (M0+ timing table, 0 wait states), "
                            "minus the empty function's return; mean over fixed random operands",
                   "baseline_call": vars(nop), "profile": profile, "ops": rows}, f, indent=2)
    lines = ["| scalar | operation | instructions | cycles (mean) | min | max | 1 WS bound |",
             "|---|---|---:|---:|---:|---:|---:|"]
    for r in rows:
        lines.append(f"| {r['scalar']} | {r['op']} | {r['instructions_mean']:.0f} | "
                     f"{r['cycles_mean']:.0f} | {r['cycles_min']} | {r['cycles_max']} | "
                     f"{r['cycles_1ws_mean']:.0f} |")
    with open(os.path.join(args.out, "ops.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


def emu_sp_reg():
    from unicorn import arm_const
    return arm_const.UC_ARM_REG_SP


# --------------------------------------------------------------------------------------------
# Variants: manifest written by the cross build, host reference builds

def variant_name(elf: str) -> str:
    base = os.path.basename(elf)
    prefix = "microkf_stm32l053_"
    return base[len(prefix):-4] if base.startswith(prefix) else base[:-4]


def load_manifest(elf: str) -> dict | None:
    path = os.path.join(os.path.dirname(elf), "microkf_firmware_variants.json")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        manifest = json.load(f)
    return manifest.get(variant_name(elf))


def build_host_reference(elf: str, host_dir: str, cxx: str) -> str | None:
    """Compiles the variant's sources for the host with host_reference.cpp; returns the
    program path (None if the manifest is missing)."""
    m = load_manifest(elf)
    if m is None:
        return None
    os.makedirs(host_dir, exist_ok=True)
    exe = os.path.join(host_dir, f"host_{variant_name(elf)}")
    # The ELF is rebuilt whenever a source changes, so a host program newer than it is current.
    if os.path.exists(exe) and os.path.getmtime(exe) >= os.path.getmtime(elf):
        return exe
    here = os.path.dirname(os.path.abspath(__file__))
    # -O1: the results do not depend on it (integer fixed point; IEEE float on SSE without
    # contraction), and Eigen-heavy sources compile markedly faster than at -O2.
    cmd = [cxx, "-std=c++17", "-O1", "-ffp-contract=off", "-fno-exceptions", "-fno-rtti",
           "-DNDEBUG", "-DEIGEN_DONT_VECTORIZE", "-DMICROKF_HOST_REFERENCE"]
    cmd += [f"-D{d}" for d in m["definitions"] if d]
    cmd += [f"-I{i}" for i in m["includes"] if i]
    cmd += [f"-isystem{i}" for i in m["system_includes"] if i]
    cmd += m["sources"] + [os.path.join(here, "host_reference.cpp"), "-o", exe]
    subprocess.run(cmd, check=True)
    return exe


def start_host_builds(elfs, host_dir, cxx):
    """Host reference builds of all variants, two at a time in the background while the
    emulator (one core) works; returns {elf: future of the program path}."""
    from concurrent.futures import ThreadPoolExecutor
    if not host_dir:
        return {}
    pool = ThreadPoolExecutor(max_workers=2)
    return {elf: pool.submit(build_host_reference, elf, host_dir, cxx) for elf in elfs}


def host_output(exe: str, samples_path: str, mode: str) -> str:
    return subprocess.run([exe, samples_path, mode], check=True,
                          capture_output=True).stdout.decode("ascii")


# --------------------------------------------------------------------------------------------
# Filter step on recorded inputs

RAW_SIZE = 12
ESTIMATE_SIZE = 12


class StepRunner:
    """The firmware after its reset code, with the filter seam called directly."""

    def __init__(self, elf: str, mode: str = "block", counting: bool = True):
        self.fw = Firmware.load(elf)
        self.emu = M0Emulator(self.fw, mode=mode, counting=counting)
        self.emu.run_reset("main")
        # Calls run on a fresh frame below main's; the buffers sit above that frame.
        top = self.emu.reg("sp") & ~7
        self.buffers = top - 128
        self.call_sp = self.buffers - 8
        self.stack_low = self.fw.symbols.get("__bss_end", (RAM_BASE, 0))[0]
        self.call("microkf_fw_reset")

    def call(self, symbol, *args, measure_stack=False):
        self.emu.uc.reg_write(emu_sp_reg(), self.call_sp)
        if measure_stack:
            self.emu.paint_stack(self.stack_low, self.call_sp)
        r0, counts = self.emu.call(symbol, *args)
        used = self.emu.stack_used(self.stack_low, self.call_sp) if measure_stack else 0
        return r0, counts, used

    def ram(self) -> bytes:
        return self.emu.read(RAM_BASE, RAM_SIZE)

    def set_ram(self, image: bytes):
        """Between two samples the whole filter state lives in RAM: copying it moves a runner
        to the same point of the recording."""
        self.emu.write(RAM_BASE, image)

    def sample(self, raw, measure=True, profile=None):
        """One sample through the seam (counts are zero on a runner without counting)."""
        self.emu.write(self.buffers, struct.pack("<6h", *raw))
        _, load, stack_load = self.call("microkf_fw_load", self.buffers, measure_stack=measure)
        self.emu.profile = profile
        _, step, stack_step = self.call("microkf_fw_step", measure_stack=measure)
        self.emu.profile = None
        out = self.buffers + 16
        self.call("microkf_fw_read", out)
        estimate = struct.unpack("<3i", self.emu.read(out, ESTIMATE_SIZE))
        words_at = self.buffers + 32
        n, _, _ = self.call("microkf_fw_state_words", words_at)
        words = struct.unpack(f"<{n}I", self.emu.read(words_at, 4 * n))
        return {"load": load, "step": step, "stack": max(stack_load, stack_step),
                "estimate": estimate, "state": words}


def demangle(names):
    """C++ names made readable (c++filt from binutils), unchanged if it is missing."""
    for tool in ("arm-none-eabi-c++filt", "c++filt"):
        try:
            out = subprocess.run([tool], input="\n".join(names), capture_output=True,
                                 text=True, check=True).stdout.splitlines()
            if len(out) == len(names):
                return out
        except (OSError, subprocess.CalledProcessError):
            continue
    return list(names)


def measured_indices(n: int, count: int, first: int) -> set[int]:
    """Samples whose cost is measured: 1..first (sample 0 only initialises the filter) and
    `count` more spread evenly over the run, so rest and motion are both represented."""
    chosen = set(range(1, min(first + 1, n)))
    if n > 1 and count > 0:
        for k in range(count):
            chosen.add(1 + (k * (n - 2)) // max(count - 1, 1))
    return {i for i in chosen if 0 < i < n}


def is_soft_double(function: str) -> bool:
    """libgcc's double-precision routines and its float/double <-> 64-bit integer conversions
    (which go through double): where the generic variants spend their conversions of floats
    and run-time double constants into the filter's scalar (scalar/fixed.hpp, tilt_units)."""
    if function.startswith(("__aeabi_d", "__aeabi_f2d", "__aeabi_i2d", "__aeabi_ui2d",
                            "__aeabi_l2d", "__aeabi_f2lz", "__aeabi_f2ulz", "__aeabi_cdcmp",
                            "__aeabi_cdrcmp")):
        return True
    return function.startswith("__") and ("df" in function or function in
                                          ("__fixsfdi", "__fixunssfdi"))


def run_step(args):
    samples = imu_samples.read(args.samples)
    if args.max_samples:
        samples = samples[:args.max_samples]
    os.makedirs(args.out, exist_ok=True)
    results, failures, profiles = [], [], {}
    measured = measured_indices(len(samples), args.measured, args.repeat_check)
    builds = start_host_builds(args.elf, args.host_dir, args.cxx)
    for elf in args.elf:
        name = variant_name(elf)
        t0 = time.time()
        expected = None
        exe = builds[elf].result() if elf in builds else None
        if exe:
            expected = host_output(exe, args.samples, "state").splitlines()[:len(samples)]
        # Two emulators of the same ELF: `runner` advances through every sample at full speed
        # (no hooks); at each measured sample its RAM is copied into `counter`, which runs that
        # one sample with the cycle model.
        runner = StepRunner(elf, counting=False)
        counter = StepRunner(elf)
        steps, loads, stack, mismatches, first_mismatch = {}, {}, 0, 0, None
        snapshots = {}
        profile: dict[str, list[int]] = {}
        floating = name.endswith("_float")
        max_rel = 0.0
        for i, raw in enumerate(samples):
            if i in measured:
                image = runner.ram()
                if len(snapshots) < args.repeat_check:
                    snapshots[i] = image
                counter.set_ram(image)
                c = counter.sample(raw, True, profile)
                steps[i] = c["step"]
                loads[i] = c["load"]
                stack = max(stack, c["stack"])
            r = runner.sample(raw, False)
            if i in measured and c["state"] != r["state"]:
                failures.append(f"{name}: the counting emulator diverged at sample {i}")
            if expected is not None:
                got = " ".join(f"{w:08x}" for w in r["state"])
                if i >= len(expected) or got != expected[i]:
                    mismatches += 1
                    if first_mismatch is None:
                        first_mismatch = (i, got, expected[i] if i < len(expected) else None)
                    if i < len(expected) and floating:
                        want = [u2f(int(w, 16)) for w in expected[i].split()]
                        max_rel = max(max_rel, float_state_difference(
                            [u2f(w) for w in r["state"]], want))
        # Determinism and the block-level model: a third emulator hooking every instruction
        # must reproduce the counts of the first measured samples exactly.
        again = StepRunner(elf, mode="instruction")
        deterministic = True
        for i, image in snapshots.items():
            again.set_ram(image)
            if vars(again.sample(samples[i], True)["step"]) != vars(steps[i]):
                deterministic = False
        mem = runner.fw.memory_report()
        scalar = next((s for s in ("q16_16", "q1_31", "float", "double") if name.endswith(s)),
                      name)
        cs = list(steps.values())
        n = len(cs)
        mean_cycles = sum(c.cycles for c in cs) / n
        row = {
            "variant": name, "scalar": scalar, "samples": len(samples), "measured": n,
            "step_instructions_mean": round(sum(c.instructions for c in cs) / n, 1),
            "step_instructions_max": max(c.instructions for c in cs),
            "step_cycles_mean": round(mean_cycles, 1),
            "step_cycles_max": max(c.cycles for c in cs),
            "step_cycles_min": min(c.cycles for c in cs),
            "step_cycles_1ws_mean": round(sum(c.cycles_1ws for c in cs) / n, 1),
            "load_cycles_mean": round(sum(c.cycles for c in loads.values()) / n, 1),
            # Self cycles of soft-double code within the step (is_soft_double), per step.
            "soft_double_cycles_mean": round(sum(v[1] for f, v in profile.items()
                                                 if is_soft_double(f)) / n, 1),
            "step_us_at_32mhz": round(mean_cycles / CLOCK_HZ * 1e6, 1),
            "cpu_load_26hz_percent": round(mean_cycles / CLOCK_HZ * RATE_HZ * 100, 3),
            "vs_paper": round(PAPER_CYCLES / mean_cycles, 2),
            "text": mem["text"], "data": mem["data"], "bss": mem["bss"], "flash": mem["flash"],
            "ram_static": mem["ram_static"], "stack_step_max": stack,
            "ram_total": mem["ram_static"] + stack,
            "host_compared": expected is not None, "state_mismatches": mismatches,
            "deterministic": deterministic, "seconds": round(time.time() - t0, 1),
        }
        results.append(row)
        top = sorted(profile.items(), key=lambda kv: -kv[1][1])[:args.profile_top]
        names = demangle([f for f, _ in top])
        profiles[name] = [{"function": names[k], "instructions": round(v[0] / n, 1),
                           "cycles": round(v[1] / n, 1), "calls": round(v[2] / n, 2)}
                          for k, (_, v) in enumerate(top)]
        host = ("bit-identical" if expected is not None and not mismatches else
                (f"{mismatches} of {len(samples)} states differ" if expected is not None
                 else "not compared"))
        print(f"  {name}: step {row['step_cycles_mean']:.0f} cycles mean "
              f"({row['step_cycles_min']}-{row['step_cycles_max']}) over {n} measured samples, "
              f"{row['step_instructions_mean']:.0f} instructions; load {row['load_cycles_mean']:.0f}; "
              f"flash {row['flash']} B, RAM {row['ram_static']} B + stack {stack} B; host {host}; "
              f"{row['seconds']} s", flush=True)
        row["float_max_scaled_difference"] = max_rel if floating else None
        float_ok = floating and max_rel <= FLOAT_STATE_TOLERANCE
        if expected is not None and mismatches and floating:
            print(f"    float: {mismatches} states differ from the host in the last bits "
                  f"(newlib's sinf/cosf/atan2f against glibc's); largest scaled difference "
                  f"{max_rel:.2e} (tolerance {FLOAT_STATE_TOLERANCE:g})")
        if expected is not None and mismatches and not float_ok:
            i, got, want = first_mismatch
            failures.append(f"{name}: state differs from the host build at sample {i}: "
                            f"emulated {got}, host {want}")
        if not deterministic:
            failures.append(f"{name}: counts differ between two emulator runs")
    write_csv(os.path.join(args.out, "steps.csv"), results)
    with open(os.path.join(args.out, "steps.json"), "w") as f:
        json.dump({"clock_hz": CLOCK_HZ, "rate_hz": RATE_HZ, "paper_cycles": PAPER_CYCLES,
                   "samples_file": os.path.basename(args.samples), "variants": results,
                   "profiles": profiles}, f, indent=2)
    with open(os.path.join(args.out, "steps.md"), "w") as f:
        f.write(steps_markdown(results))
    with open(os.path.join(args.out, "profiles.md"), "w") as f:
        for name, rows in profiles.items():
            f.write(f"### {name}: cycles per step by function (self, mean)\n\n"
                    "| function | calls | instructions | cycles |\n|---|---:|---:|---:|\n")
            for r in rows:
                fn = r["function"] if len(r["function"]) < 90 else r["function"][:87] + "..."
                f.write(f"| `{fn}` | {r['calls']:.2f} | {r['instructions']:.0f} | "
                        f"{r['cycles']:.0f} |\n")
            f.write("\n")
    print(steps_markdown(results))
    for msg in failures:
        print("FAIL:", msg)
    return 1 if failures else 0


TILT_FILTERS = ("kf_", "ekf_", "ukf_", "hybrid_", "fast_ekf_")
# Variants whose goals run.sh always gates (the others are gated with MICROKF_CM0_GATE_GOALS=1):
# the structure-aware tilt EKF meets them; emulated counts are deterministic, so a gate cannot
# flake.
GATED_VARIANTS = ("fast_ekf_q16_16", "fast_ekf_float")


def is_tilt_variant(name: str) -> bool:
    """The goals are for the tilt filter; other variants (the integrator placeholder that
    smoke-tests the seam) are measured but not judged."""
    return name.startswith(TILT_FILTERS)


def goal_text(row):
    if not is_tilt_variant(row["variant"]):
        return "(not the tilt filter: no goal)"
    g = GOALS.get(row["scalar"])
    parts = []
    if g:
        parts.append(f"cycles {'met' if row['step_cycles_max'] <= g['cycles'] else 'NOT met'} "
                     f"(<= {g['cycles']})")
        parts.append(f"flash {'met' if row['flash'] <= g['flash'] else 'NOT met'} "
                     f"(<= {g['flash'] // 1024} KB)")
    parts.append(f"RAM {'met' if row['ram_total'] <= RAM_GOAL else 'NOT met'} (<= 1 KB)")
    return ", ".join(parts)


def steps_markdown(rows):
    lines = ["| variant | instructions | est. cycles (mean) | max | 1 WS bound | time at 32 MHz | "
             "CPU at 26 Hz | paper (37,760) / this | load (mean) | flash (text+data) | RAM static | "
             "step stack | host match | goals |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---|"]
    for r in rows:
        if not r["host_compared"]:
            match = "-"
        elif not r["state_mismatches"]:
            match = "bit-identical"
        elif r.get("float_max_scaled_difference") is not None:
            match = (f"{r['state_mismatches']}/{r['samples']} differ in last bits "
                     f"(max scaled diff. {r['float_max_scaled_difference']:.1e}, tolerance {FLOAT_STATE_TOLERANCE:g})")
        else:
            match = f"{r['state_mismatches']}/{r['samples']} differ"
        lines.append(
            f"| {r['variant']} | {r['step_instructions_mean']:.0f} | {r['step_cycles_mean']:.0f} | "
            f"{r['step_cycles_max']} | {r['step_cycles_1ws_mean']:.0f} | "
            f"{r['step_us_at_32mhz']:.1f} us | {r['cpu_load_26hz_percent']:.3f} % | "
            f"{r['vs_paper']:.2f} | {r['load_cycles_mean']:.0f} | {r['flash']} B | {r['ram_static']} B | "
            f"{r['stack_step_max']} B | {match} | {goal_text(r)} |")
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------------------------
# Firmware in the loop

def float_state_difference(a, b) -> float:
    """Largest difference between two float states [theta, b, P00, P01, P10, P11] (SI units),
    each term divided by its tolerance scale: angle by 1 rad, bias by 0.1 rad/s, P(i,j) by
    sqrt(P(i,i) P(j,j)) (so a covariance term is compared with its own size)."""
    d = [abs(a[0] - b[0]), abs(a[1] - b[1]) * 10.0]
    for k, (i, j) in enumerate(((0, 0), (0, 1), (1, 0), (1, 1))):
        scale = max(abs(b[2 + 3 * i] * b[2 + 3 * j]), 1e-30) ** 0.5
        d.append(abs(a[2 + k] - b[2 + k]) / scale)
    return max(d)


def same_line(a: str, b: str, floating: bool) -> bool:
    """UART lines agree: exactly for fixed point; for float, the printed integers (mdeg, mdeg/s)
    may differ by FLOAT_LINE_TOLERANCE where a last-bit libm difference crosses a rounding
    boundary (see FLOAT_STATE_TOLERANCE)."""
    if a == b:
        return True
    if not floating or a.startswith("#") or b.startswith("#"):
        return False
    fa, fb = a.split(","), b.split(",")
    if len(fa) != len(fb) or fa[0] != fb[0] or fa[3:] != fb[3:]:
        return False
    return all(abs(int(x) - int(y)) <= FLOAT_LINE_TOLERANCE for x, y in zip(fa[1:3], fb[1:3]))


def run_fil(args):
    samples = imu_samples.read(args.samples)
    if args.max_samples:
        samples = samples[:args.max_samples]
    os.makedirs(args.out, exist_ok=True)
    trimmed = os.path.join(args.out, "fil_samples.csv")
    imu_samples.write(samples, trimmed)
    failures, rows = [], []
    builds = start_host_builds(args.elf, args.host_dir, args.cxx)
    for elf in args.elf:
        name = variant_name(elf)
        t0 = time.time()
        board = Board(samples)
        emu = M0Emulator(Firmware.load(elf), board)
        reset = emu.run_reset("main")
        # A firmware that stops consuming samples (e.g. it found no IMU) must not run forever:
        # allow generously more instructions per sample than any variant needs (< 100,000).
        limit = args.max_instructions or (len(samples) + 2) * 500_000
        emu.run_until(emu.fw.address("main"), 0x1FFF0000, limit)
        text = board.uart_out.decode("ascii", errors="replace")
        with open(os.path.join(args.out, f"uart_{name}.txt"), "w", newline="") as f:
            f.write(text)
        lines = text.splitlines()
        data_lines = [l for l in lines if l and not l.startswith("#")]
        step_us = [int(l.split(",")[-1]) for l in data_lines]
        row = {"variant": name, "samples_fed": board.imu.samples_read,
               "lines": len(data_lines), "reset_cycles": reset.cycles,
               "instructions": emu.total.instructions,
               "step_us_mean": round(sum(step_us) / len(step_us), 1) if step_us else None,
               "step_us_max": max(step_us) if step_us else None,
               "host_compared": False, "mismatches": None}
        if not emu.stopped_by_device:
            failures.append(f"{name}: the firmware did not consume all samples")
        if len(data_lines) != len(samples):
            failures.append(f"{name}: {len(data_lines)} output lines for {len(samples)} samples")
        exe = builds[elf].result() if elf in builds else None
        if exe:
            expected = host_output(exe, trimmed, "uart").splitlines()
            strip = lambda ls: [l.rsplit(",", 1)[0] if l and not l.startswith("#") else l
                                for l in ls]
            got, want = strip(lines), strip(expected)
            floating = name.endswith("_float")
            mismatches = sum(1 for a, b in zip(got, want) if not same_line(a, b, floating))
            mismatches += abs(len(got) - len(want))
            row["host_compared"] = True
            row["mismatches"] = mismatches
            if mismatches:
                first = next((i for i, (a, b) in enumerate(zip(got, want))
                              if not same_line(a, b, floating)),
                             min(len(got), len(want)))
                failures.append(f"{name}: UART output differs from the host build at line "
                                f"{first}: {got[first] if first < len(got) else None!r} vs "
                                f"{want[first] if first < len(want) else None!r}")
        row["seconds"] = round(time.time() - t0, 1)
        rows.append(row)
        print(f"  {name}: {row['lines']} lines over emulated USART2, step {row['step_us_mean']} us "
              f"mean by the firmware's own TIM2 timing, host "
              f"{'identical' if row['mismatches'] == 0 else row['mismatches']}, {row['seconds']} s")
    write_csv(os.path.join(args.out, "fil.csv"), rows)
    for msg in failures:
        print("FAIL:", msg)
    return 1 if failures else 0


# --------------------------------------------------------------------------------------------

def write_csv(path, rows):
    if not rows:
        open(path, "w").close()
        return
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)


def goal_failures(rows, only=None):
    """Unmet goals of the tilt variants (of those named in `only`, if given)."""
    failed = []
    for r in rows:
        if not is_tilt_variant(r["variant"]):
            continue
        if only is not None and r["variant"] not in only:
            continue
        g = GOALS.get(r["scalar"])
        if g and r["step_cycles_max"] > g["cycles"]:
            failed.append(f"{r['variant']}: step {r['step_cycles_max']} cycles > {g['cycles']}")
        if g and r["flash"] > g["flash"]:
            failed.append(f"{r['variant']}: flash {r['flash']} B > {g['flash']} B")
        if r["ram_total"] > RAM_GOAL:
            failed.append(f"{r['variant']}: RAM {r['ram_total']} B > {RAM_GOAL} B")
    return failed


def run_goals(args):
    with open(os.path.join(args.out_dir, "steps.json")) as f:
        rows = json.load(f)["variants"]
    only = [v for v in args.variants.split(",") if v] if args.variants else None
    failed = goal_failures(rows, only)
    for msg in failed:
        print("GOAL NOT MET:", msg)
    judged = [r["variant"] for r in rows if is_tilt_variant(r["variant"])
              and (only is None or r["variant"] in only)]
    print(f"goals gated on {', '.join(judged) if judged else 'no variant'}: "
          f"{'FAILED' if failed else 'met'}")
    return 1 if failed else 0


def run_report(args):
    """The markdown report of one run (tables from the files the other commands wrote)."""
    d = args.out_dir
    parts = ["# Emulated Cortex-M0+ (STM32L053) benchmark", "",
             "Estimated cycles from the Cortex-M0+ timing table (ARM DDI0484C table 3-1, single-"
             "cycle multiplier) at 0 wait states, with a crude 1-wait-state bound (+1 per taken "
             "branch and per data load from flash); instruction counts are exact for the "
             "emulated code. Time and CPU load at 32 MHz and 26 Hz. The paper's figure is "
             f"{PAPER_CYCLES:,} cycles (1.18 ms at 32 MHz).", ""]
    if os.path.exists(os.path.join(d, "steps.md")):
        parts += ["## Filter step per firmware variant", "",
                  "One call of the firmware's `microkf_fw_step()` per recorded sample (inputs "
                  "already converted to the filter's scalar), flash = text + data of the whole "
                  "firmware, RAM = static data + bss (the linker's stack reserve not counted) "
                  "plus the deepest stack the step used (painted-stack measurement).", "",
                  open(os.path.join(d, "steps.md")).read()]
        with open(os.path.join(d, "steps.json")) as f:
            rows = json.load(f)["variants"]
        failed = goal_failures(rows)
        gated = [v for v in GATED_VARIANTS if any(r["variant"] == v for r in rows)]
        parts += ["Goals not met: " + ("; ".join(failed) if failed else "none"), "",
                  "Always gated (run.sh): " + (", ".join(gated) if gated else "none") +
                  "; every tilt variant with MICROKF_CM0_GATE_GOALS=1.", ""]
    if os.path.exists(os.path.join(d, "fil.csv")):
        with open(os.path.join(d, "fil.csv")) as f:
            fil = list(csv.DictReader(f))
        parts += ["## Firmware in the loop", "",
                  "The unchanged image from its reset vector; LSM6DS3 on I2C1 and USART2 "
                  "emulated; step_us as the firmware itself measures it with TIM2 (emulated "
                  "from the cycle estimate).", "",
                  "| variant | samples | UART lines | step_us mean | max | UART vs host |",
                  "|---|---:|---:|---:|---:|---|"]
        for r in fil:
            match = ("identical" if r["mismatches"] == "0" else
                     (f"{r['mismatches']} lines differ" if r["host_compared"] == "True" else "-"))
            parts.append(f"| {r['variant']} | {r['samples_fed']} | {r['lines']} | "
                         f"{r['step_us_mean']} | {r['step_us_max']} | {match} |")
        parts.append("")
    if os.path.exists(os.path.join(d, "ops.md")):
        parts += ["## Single operations", "",
                  "Cycles per call, including the BL and the wrapper's push/pop, minus the empty "
                  "function's return; mean over 64 fixed pseudo-random operands.", "",
                  open(os.path.join(d, "ops.md")).read()]
    print("\n".join(parts))
    return 0


def run_samples(args):
    samples = imu_samples.convert(args.csv, args.duration, args.gyro_bias_dps)
    imu_samples.write(samples, args.out)
    print(f"{len(samples)} samples at 26 Hz -> {args.out}")
    return 0


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="cmd", required=True)
    o = sub.add_parser("ops")
    o.add_argument("elf")
    o.add_argument("--out", required=True)
    o.add_argument("--count", type=int, default=64)
    o.add_argument("--seed", default="microkf")
    o.add_argument("--samples", help="samples_26hz.csv: adds sin/cos/atan2 at the recording's "
                                     "accelerometer angles")
    for name in ("step", "fil"):
        s = sub.add_parser(name)
        s.add_argument("elf", nargs="+")
        s.add_argument("--samples", required=True)
        s.add_argument("--out", required=True)
        s.add_argument("--host-dir")
        s.add_argument("--cxx", default=os.environ.get("CXX", "c++"))
        s.add_argument("--max-samples", type=int, default=0)
        if name == "step":
            s.add_argument("--repeat-check", type=int, default=4,
                           help="first samples re-run per instruction as the determinism check")
            s.add_argument("--measured", type=int, default=32,
                           help="samples (spread over the run) whose cost is measured")
            s.add_argument("--profile-top", type=int, default=12)
        else:
            s.add_argument("--max-instructions", type=int, default=0,
                           help="instruction limit of the run (default: 500,000 per sample)")
    for name in ("report", "goals"):
        r = sub.add_parser(name)
        r.add_argument("out_dir")
        if name == "goals":
            r.add_argument("--variants", default="",
                           help="comma-separated variants to judge (default: every tilt variant)")
    c = sub.add_parser("samples")
    c.add_argument("csv")
    c.add_argument("--out", required=True)
    c.add_argument("--duration", type=float)
    c.add_argument("--gyro-bias-dps", type=float, default=0.0)
    args = p.parse_args()
    try:
        return {"ops": run_ops, "step": run_step, "fil": run_fil, "samples": run_samples,
                "report": run_report, "goals": run_goals}[args.cmd](args)
    except EmulationError as exc:
        print(f"FAIL: emulation error: {exc}")
        return 1


if __name__ == "__main__":
    sys.exit(main())
