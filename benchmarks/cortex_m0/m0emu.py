"""Cortex-M0+ emulation with an instruction-level cycle estimate.

Runs a real firmware ELF on Unicorn (Cortex-M0 CPU model, Thumb, M-class), decodes every
executed instruction with Capstone and weights it by the Cortex-M0+ timing table (ARM DDI0484C,
table 3-1; fast single-cycle multiplier). Counts depend only on the ELF and the inputs, so they
repeat exactly across runs, processes and hosts.

Cycle model (0 wait states):
  ALU, MOV, MULS, shifts, compares, extends ......... 1
  LDR*/STR* (single) ................................ 2
  LDM/STM, PUSH, POP without PC ..................... 1 + N registers
  POP with PC ....................................... 3 + N
  B (unconditional), B<cc> taken .................... 2     B<cc> not taken ... 1
  BL ................................................ 3     BX, BLX ........... 2
  MOV/ADD with PC as destination .................... 2
  MRS, MSR, DMB, DSB, ISB ........................... 3
A taken conditional branch is detected from the next executed address.

1-wait-state bound (crude, as the notes say): add one cycle per taken branch (including BL, BX,
BLX, POP {.., pc} and PC writes: the pipeline refills from flash) and one per data load from
flash (literal pools, constant tables). The STM32L0 prefetch buffer hides part of this on
straight-line code, so the truth lies between the two figures.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass, field

from capstone import CS_ARCH_ARM, CS_MODE_MCLASS, CS_MODE_THUMB, Cs
from capstone import arm_const as cs_arm
from elftools.elf.elffile import ELFFile
from elftools.elf.sections import SymbolTableSection
from unicorn import UC_ARCH_ARM, UC_HOOK_BLOCK, UC_HOOK_CODE, UC_HOOK_MEM_READ, UC_MODE_MCLASS, UC_MODE_THUMB, Uc
from unicorn import UcError
from unicorn import arm_const as uc_arm

FLASH_BASE = 0x08000000
FLASH_SIZE = 64 * 1024
RAM_BASE = 0x20000000
RAM_SIZE = 8 * 1024
# Where called functions return to: an unmapped-for-code page the emulator stops at.
STOP_ADDRESS = 0x1FFF0000
STOP_PAGE = 0x1000
STACK_PAINT = 0xA5


class EmulationError(RuntimeError):
    pass


@dataclass
class Counts:
    """Totals of one measured run."""

    instructions: int = 0
    cycles: int = 0          # 0 wait states
    taken_branches: int = 0
    flash_loads: int = 0

    @property
    def cycles_1ws(self) -> int:
        return self.cycles + self.taken_branches + self.flash_loads

    def __sub__(self, other: "Counts") -> "Counts":
        return Counts(self.instructions - other.instructions, self.cycles - other.cycles,
                      self.taken_branches - other.taken_branches,
                      self.flash_loads - other.flash_loads)


# Instruction classes for the timing table.
_NORMAL, _COND_BRANCH, _ALWAYS_TAKEN = 0, 1, 2


def _classify(insn) -> tuple[int, int]:
    """(base cycles, kind) of one decoded Thumb instruction."""
    mnem = insn.mnemonic.split(".")[0]
    ops = insn.operands
    if insn.id == cs_arm.ARM_INS_B:
        if insn.cc not in (cs_arm.ARM_CC_AL, cs_arm.ARM_CC_INVALID):
            return 1, _COND_BRANCH      # 2 if taken, decided at the next instruction
        return 2, _ALWAYS_TAKEN
    if insn.id == cs_arm.ARM_INS_BL:
        return 3, _ALWAYS_TAKEN
    if insn.id in (cs_arm.ARM_INS_BX, cs_arm.ARM_INS_BLX):
        return 2, _ALWAYS_TAKEN
    if insn.id == cs_arm.ARM_INS_POP:
        regs = [op.reg for op in ops]
        if cs_arm.ARM_REG_PC in regs:
            return 3 + len(regs), _ALWAYS_TAKEN
        return 1 + len(regs), _NORMAL
    if insn.id == cs_arm.ARM_INS_PUSH:
        return 1 + len(ops), _NORMAL
    if mnem.startswith(("ldm", "stm")):
        return 1 + len(ops) - 1, _NORMAL   # first operand is the base register
    if mnem.startswith(("ldr", "str")):
        return 2, _NORMAL
    if mnem in ("mrs", "msr", "dmb", "dsb", "isb"):
        return 3, _NORMAL
    if mnem in ("mov", "add") and ops and ops[0].type == cs_arm.ARM_OP_REG \
            and ops[0].reg == cs_arm.ARM_REG_PC:
        return 2, _ALWAYS_TAKEN
    return 1, _NORMAL


@dataclass
class Firmware:
    path: str
    segments: list = field(default_factory=list)   # (load address, bytes)
    symbols: dict = field(default_factory=dict)    # name -> (address, size)
    entry: int = 0
    sections: dict = field(default_factory=dict)   # name -> (address, size)

    @classmethod
    def load(cls, path: str) -> "Firmware":
        fw = cls(path)
        with open(path, "rb") as f:
            elf = ELFFile(f)
            fw.entry = elf.header.e_entry
            for seg in elf.iter_segments():
                if seg["p_type"] == "PT_LOAD" and seg["p_filesz"] > 0:
                    # Load at the physical (flash) address: .data's initial values live in flash
                    # and the firmware's own reset handler copies them to RAM.
                    fw.segments.append((seg["p_paddr"], seg.data()))
            for sec in elf.iter_sections():
                if sec.name:
                    fw.sections[sec.name] = (sec["sh_addr"], sec["sh_size"])
                if isinstance(sec, SymbolTableSection):
                    for sym in sec.iter_symbols():
                        if sym.name and sym["st_info"]["type"] in ("STT_FUNC", "STT_OBJECT",
                                                                   "STT_NOTYPE"):
                            fw.symbols.setdefault(sym.name, (sym["st_value"], sym["st_size"]))
        return fw

    def address(self, name: str) -> int:
        if name not in self.symbols:
            raise EmulationError(f"{self.path}: no symbol {name}")
        return self.symbols[name][0]

    def section_size(self, name: str) -> int:
        return self.sections.get(name, (0, 0))[1]

    def memory_report(self) -> dict:
        """text/data/bss as arm-none-eabi-size reports them, plus static RAM without the
        stack reserve the linker script keeps free."""
        text = sum(self.section_size(s) for s in (".isr_vector", ".text", ".ARM.exidx",
                                                   ".init_array"))
        data = self.section_size(".data")
        bss = self.section_size(".bss")
        return {"text": text, "data": data, "bss": bss, "flash": text + data,
                "ram_static": data + bss}


class Peripherals:
    """Memory-mapped I/O seen by the firmware. The base class answers as idle, always-ready
    hardware: registers read back what was written, and the few status bits the firmware polls
    (clock ready, regulator settled, UART ready) read as done. Subclasses add devices."""

    REGIONS = [(0x40000000, 0x30000), (0x50000000, 0x2000)]

    def __init__(self):
        self.regs: dict[int, int] = {}
        self.emu: "M0Emulator | None" = None
        self.uart_out = bytearray()

    def attach(self, emu: "M0Emulator"):
        self.emu = emu

    def read(self, address: int, size: int) -> int:
        value = self.regs.get(address & ~3, 0)
        if address == 0x40021000:                      # RCC_CR: ready flags follow the enables
            if value & 1:
                value |= 1 << 2                        # HSI16RDYF
            if value & (1 << 24):
                value |= 1 << 25                       # PLLRDY
            else:
                value &= ~(1 << 25)
        elif address == 0x4002100C:                    # RCC_CFGR: SWS follows SW
            value = (value & ~0xC) | ((value & 3) << 2)
        elif address == 0x40007004:                    # PWR_CSR: VOSF clear (regulator ready)
            value &= ~(1 << 4)
        elif address == 0x4000441C:                    # USART2_ISR: TXE and TC always set
            value |= (1 << 7) | (1 << 6)
        elif address == 0x40000024:                    # TIM2_CNT
            value = self.timer_count()
        shift = (address & 3) * 8
        return (value >> shift) & ((1 << (8 * size)) - 1)

    def write(self, address: int, size: int, value: int):
        if address == 0x40004428:                      # USART2_TDR
            self.uart_out.append(value & 0xFF)
            return
        word = address & ~3
        shift = (address & 3) * 8
        mask = ((1 << (8 * size)) - 1) << shift
        self.regs[word] = (self.regs.get(word, 0) & ~mask) | ((value << shift) & mask)

    def timer_count(self) -> int:
        """TIM2 counting at 1 MHz from a 32 MHz clock: the emulator's own cycle estimate
        (0 wait states) divided by the prescaler, so the firmware's step timing is
        deterministic and matches the cycle model."""
        if self.emu is None or not (self.regs.get(0x40000000, 0) & 1):
            return 0
        prescaler = self.regs.get(0x40000028, 0) + 1
        return (self.emu.total.cycles // prescaler) & 0xFFFF


class M0Emulator:
    """mode "block" (default) weights whole translated blocks at once (a block is straight-line
    code whose only possible branch is its last instruction, so the totals are the same as per
    instruction, several times faster); mode "instruction" hooks every instruction (the
    reference, used by the self-check)."""

    def __init__(self, firmware: Firmware, peripherals: Peripherals | None = None,
                 mode: str = "block", counting: bool = True):
        self.fw = firmware
        self.uc = Uc(UC_ARCH_ARM, UC_MODE_THUMB | UC_MODE_MCLASS)
        self.uc.ctl_set_cpu_model(uc_arm.UC_CPU_ARM_CORTEX_M0)
        self.cs = Cs(CS_ARCH_ARM, CS_MODE_THUMB | CS_MODE_MCLASS)
        self.cs.detail = True
        self.uc.mem_map(FLASH_BASE, FLASH_SIZE)
        self.uc.mem_map(RAM_BASE, RAM_SIZE)
        self.uc.mem_map(STOP_ADDRESS, STOP_PAGE)
        for address, data in firmware.segments:
            if not (FLASH_BASE <= address and address + len(data) <= FLASH_BASE + FLASH_SIZE):
                raise EmulationError(f"segment at {address:#x} is outside flash")
            self.uc.mem_write(address, data)
        self.periph = peripherals or Peripherals()
        self.periph.attach(self)
        for base, size in self.periph.REGIONS:
            self.uc.mmio_map(base, size, self._mmio_read, base, self._mmio_write, base)
        self.total = Counts()
        self.stopped_by_device = False   # a device model ended the run (emu_stop)
        self._decoded: dict[int, tuple[int, int, int]] = {}
        self._pending: int | None = None   # fall-through address of the last conditional branch
        self._blocks: dict[int, tuple[int, int, int, int]] = {}
        if mode not in ("instruction", "block"):
            raise ValueError(mode)
        self.mode = mode
        # function -> [instructions, cycles, entries]; entries counts blocks that start at the
        # function's first instruction (its calls, for routines that do not loop back there).
        self.profile: dict[str, list[int]] | None = None
        self._functions = sorted((addr & ~1, size, name) for name, (addr, size)
                                 in firmware.symbols.items() if size and addr >= FLASH_BASE)
        self._function_starts = [f[0] for f in self._functions]
        self._function_start_set = set(self._function_starts)
        # Without counting the firmware runs at full emulator speed (no hooks), e.g. to advance
        # the filter through samples whose cost is not measured. Hooks are fixed for the life of
        # the emulator: Unicorn compiles them into its translated code, and flushing that is slow.
        self.counting = counting
        if counting:
            self._install_hooks()

    def _install_hooks(self):
        if self.mode == "instruction":
            self.uc.hook_add(UC_HOOK_CODE, self._on_code)
        else:
            self.uc.hook_add(UC_HOOK_BLOCK, self._on_block)
        self.uc.hook_add(UC_HOOK_MEM_READ, self._on_flash_read,
                         begin=FLASH_BASE, end=FLASH_BASE + FLASH_SIZE - 1)

    def function_at(self, address: int) -> str:
        import bisect
        i = bisect.bisect_right(self._function_starts, address) - 1
        if i >= 0:
            start, size, name = self._functions[i]
            if address < start + size:
                return name
        return f"?{address:#x}"

    # --- hooks -------------------------------------------------------------------------
    def _mmio_read(self, uc, offset, size, base):
        return self.periph.read(base + offset, size)

    def _mmio_write(self, uc, offset, size, value, base):
        self.periph.write(base + offset, size, value)

    def _decode(self, address: int):
        code = bytes(self.uc.mem_read(address, 4))
        insn = next(self.cs.disasm(code, address, 1), None)
        if insn is None:
            raise EmulationError(f"cannot decode instruction at {address:#x}")
        base, kind = _classify(insn)
        entry = (base, kind, insn.size)
        self._decoded[address] = entry
        return entry

    def _on_code(self, uc, address, size, user):
        total = self.total
        if self._pending is not None:
            if address != self._pending:
                total.cycles += 1                      # taken: 2 cycles instead of 1
                total.taken_branches += 1
            self._pending = None
        entry = self._decoded.get(address)
        if entry is None:
            entry = self._decode(address)
        base, kind, isize = entry
        total.instructions += 1
        total.cycles += base
        if kind == _COND_BRANCH:
            self._pending = address + isize
        elif kind == _ALWAYS_TAKEN:
            total.taken_branches += 1

    def _block_cost(self, address: int, size: int):
        """(instructions, base cycles, always-taken branches, conditional-branch fall-through
        address or 0) of the block [address, address + size)."""
        count = cycles = taken = 0
        fallthrough = 0
        end = address + size
        pc = address
        while pc < end:
            base, kind, isize = self._decoded.get(pc) or self._decode(pc)
            count += 1
            cycles += base
            if kind == _ALWAYS_TAKEN:
                taken += 1
            if kind == _COND_BRANCH:
                if pc + isize != end:
                    raise EmulationError(f"conditional branch inside a block at {pc:#x}")
                fallthrough = pc + isize
            pc += isize
        entry = (count, cycles, taken, fallthrough)
        self._blocks[(address, size)] = entry
        return entry

    def _on_block(self, uc, address, size, user):
        total = self.total
        if self._pending is not None:
            if address != self._pending:
                total.cycles += 1
                total.taken_branches += 1
            self._pending = None
        entry = self._blocks.get((address, size))
        if entry is None:
            entry = self._block_cost(address, size)
        count, cycles, taken, fallthrough = entry
        total.instructions += count
        total.cycles += cycles
        if self.profile is not None:
            slot = self.profile.setdefault(self.function_at(address), [0, 0, 0])
            slot[0] += count
            slot[1] += cycles
            if address in self._function_start_set:
                slot[2] += 1
        total.taken_branches += taken
        if fallthrough:
            self._pending = fallthrough

    def _on_flash_read(self, uc, access, address, size, value, user):
        self.total.flash_loads += 1

    def _settle_pending(self, final_pc: int):
        if self._pending is not None:
            if final_pc != self._pending:
                self.total.cycles += 1
                self.total.taken_branches += 1
            self._pending = None

    # --- running -----------------------------------------------------------------------
    def reg(self, name: str) -> int:
        return self.uc.reg_read(getattr(uc_arm, f"UC_ARM_REG_{name.upper()}"))

    def run_reset(self, until_symbol: str = "main", max_instructions: int = 5_000_000) -> Counts:
        """Runs the firmware's own reset sequence (vector table: initial SP, reset handler)
        until `until_symbol` is reached. Returns the counts of the start-up code."""
        sp, reset = struct.unpack("<II", bytes(self.uc.mem_read(FLASH_BASE, 8)))
        self.uc.reg_write(uc_arm.UC_ARM_REG_SP, sp)
        target = self.fw.address(until_symbol) & ~1
        before = Counts(**vars(self.total))
        self._emulate(reset | 1, target, max_instructions)
        return self.total - before

    def call(self, symbol: str, *args: int, max_instructions: int = 20_000_000) -> tuple[int, Counts]:
        """Calls a function by AAPCS (up to four word arguments in r0-r3, LR = stop address)
        from the current machine state; returns (r0, counts of the call)."""
        if len(args) > 4:
            raise EmulationError("at most four register arguments")
        for i, value in enumerate(args):
            self.uc.reg_write(getattr(uc_arm, f"UC_ARM_REG_R{i}"), value & 0xFFFFFFFF)
        self.uc.reg_write(uc_arm.UC_ARM_REG_LR, STOP_ADDRESS | 1)
        before = Counts(**vars(self.total))
        self._emulate(self.fw.address(symbol) | 1, STOP_ADDRESS, max_instructions)
        return self.reg("r0"), self.total - before

    def run_until(self, start: int, stop: int, max_instructions: int) -> Counts:
        before = Counts(**vars(self.total))
        self._emulate(start | 1, stop, max_instructions)
        return self.total - before

    def _emulate(self, start: int, stop: int, max_instructions: int):
        try:
            self.uc.emu_start(start, stop, count=max_instructions)
        except UcError as exc:
            pc = self.reg("pc")
            raise EmulationError(f"{exc} at pc={pc:#010x} (lr={self.reg('lr'):#010x})") from exc
        pc = self.reg("pc")
        self._settle_pending(pc)
        if self.stopped_by_device:
            return
        if (pc & ~1) != (stop & ~1):
            raise EmulationError(f"stopped at {pc:#010x} before reaching {stop:#010x} "
                                 f"(instruction limit {max_instructions}?)")

    # --- memory helpers ----------------------------------------------------------------
    def write(self, address: int, data: bytes):
        self.uc.mem_write(address, data)

    def read(self, address: int, size: int) -> bytes:
        return bytes(self.uc.mem_read(address, size))

    def paint_stack(self, low: int, high: int):
        """Fills [low, high) with a pattern so that the deepest stack use can be found later."""
        self.uc.mem_write(low, bytes([STACK_PAINT]) * (high - low))

    def stack_used(self, low: int, high: int) -> int:
        """Bytes below `high` that no longer hold the paint pattern (deepest use since
        paint_stack, word granularity)."""
        data = self.read(low, high - low)
        untouched = len(data) - len(data.lstrip(bytes([STACK_PAINT])))
        return (high - low) - (untouched & ~3)
