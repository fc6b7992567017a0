"""The STM32L053 board the firmware-in-the-loop run sees: I2C1 with an LSM6DS3 register model
replaying recorded samples, USART2 capturing text, TIM2 counting emulated time.

I2C1 follows the STM32L0 I2C master sequence (RM0367 23.4.8-23.4.9): a write of CR2 with START
begins a transfer of NBYTES to SADD; TXIS asks for each byte to send, TC marks the end of a
transfer without AUTOEND (a repeated start follows), RXNE announces each received byte,
STOPF the automatic stop. An address other than the IMU's is not acknowledged (NACKF).

The IMU model (LSM6DS3 datasheet, section 9): WHO_AM_I 0x69; CTRL1_XL, CTRL2_G, CTRL3_C store
what is written; STATUS_REG reports both data-ready bits while an unread sample is pending;
a burst read starting at OUTX_L_G returns gyro x/y/z then accel x/y/z of the current sample
(little endian, auto-increment as CTRL3_C IF_INC selects) and makes the next recorded sample
pending. Time between samples is not emulated: the next sample is ready as soon as the
firmware polls, so no cycles are spent in waiting loops. Once the recording is exhausted the
next STATUS_REG poll stops the emulation.
"""

from __future__ import annotations

import struct

from m0emu import Peripherals

I2C1 = 0x40005400
CR2, ISR, ICR, RXDR, TXDR = 0x04, 0x18, 0x1C, 0x24, 0x28
ISR_TXIS, ISR_RXNE, ISR_NACKF, ISR_STOPF, ISR_TC = 1 << 1, 1 << 2, 1 << 4, 1 << 5, 1 << 6
IMU_ADDRESS = 0x6A
WHO_AM_I, CTRL1_XL, CTRL2_G, CTRL3_C, STATUS_REG, OUTX_L_G = 0x0F, 0x10, 0x11, 0x12, 0x1E, 0x22


class Lsm6ds3:
    def __init__(self, samples):
        self.samples = list(samples)
        self.next_index = 0
        self.registers = bytearray(128)
        self.registers[WHO_AM_I] = 0x69
        self.registers[CTRL3_C] = 0x04       # IF_INC is set at reset
        self.pointer = 0
        self.exhausted = False
        self.samples_read = 0

    def configured(self) -> bool:
        return self.registers[CTRL1_XL] != 0 and self.registers[CTRL2_G] != 0

    def begin_read(self):
        if self.pointer == OUTX_L_G and self.configured():
            if self.next_index < len(self.samples):
                sample = self.samples[self.next_index]
                self.registers[OUTX_L_G:OUTX_L_G + 12] = struct.pack("<6h", *sample)
                self.next_index += 1
                self.samples_read += 1
        elif self.pointer == STATUS_REG:
            if self.next_index >= len(self.samples):
                self.exhausted = True
            ready = self.configured() and self.next_index < len(self.samples)
            self.registers[STATUS_REG] = 0x03 if ready else 0x00

    def read_byte(self) -> int:
        value = self.registers[self.pointer & 0x7F]
        if self.registers[CTRL3_C] & 0x04:
            self.pointer = (self.pointer + 1) & 0x7F
        return value

    def write_byte(self, value: int):
        self.registers[self.pointer & 0x7F] = value & 0xFF
        if self.registers[CTRL3_C] & 0x04:
            self.pointer = (self.pointer + 1) & 0x7F


class Board(Peripherals):
    def __init__(self, samples):
        super().__init__()
        self.imu = Lsm6ds3(samples)
        self.transfer = None    # dict: read, remaining, autoend, first
        self.flags = 0
        self.nacks = 0

    def read(self, address, size):
        if I2C1 <= address < I2C1 + 0x400:
            offset = address - I2C1
            if offset == ISR:
                return self._isr()
            if offset == RXDR:
                return self._rx()
        return super().read(address, size)

    def write(self, address, size, value):
        if I2C1 <= address < I2C1 + 0x400:
            offset = address - I2C1
            if offset == CR2 and value & (1 << 13):
                super().write(address, size, value & ~(1 << 13))
                self._start(value)
                return
            if offset == TXDR:
                self._tx(value)
                return
            if offset == ICR:
                self.flags &= ~(value & (ISR_STOPF | ISR_NACKF))
                return
        super().write(address, size, value)

    def _start(self, cr2):
        address7 = (cr2 >> 1) & 0x7F
        nbytes = (cr2 >> 16) & 0xFF
        self.flags &= ~ISR_TC
        if address7 != IMU_ADDRESS:
            self.flags |= ISR_NACKF | ISR_STOPF
            self.transfer = None
            self.nacks += 1
            return
        self.transfer = {"read": bool(cr2 & (1 << 10)), "remaining": nbytes,
                         "autoend": bool(cr2 & (1 << 25)), "first": True}
        if self.transfer["read"]:
            self.imu.begin_read()
            if self.imu.exhausted and self.emu is not None:
                self.emu.uc.emu_stop()
                self.emu.stopped_by_device = True

    def _finish(self):
        if self.transfer["autoend"]:
            self.flags |= ISR_STOPF
        else:
            self.flags |= ISR_TC
        self.transfer = None

    def _isr(self):
        value = self.flags
        t = self.transfer
        if t is not None and t["remaining"] > 0:
            value |= ISR_RXNE if t["read"] else ISR_TXIS
        return value

    def _tx(self, value):
        t = self.transfer
        if t is None or t["read"] or t["remaining"] == 0:
            return
        if t["first"]:
            self.imu.pointer = value & 0x7F
            t["first"] = False
        else:
            self.imu.write_byte(value)
        t["remaining"] -= 1
        if t["remaining"] == 0:
            self._finish()

    def _rx(self):
        t = self.transfer
        if t is None or not t["read"] or t["remaining"] == 0:
            return 0
        value = self.imu.read_byte()
        t["remaining"] -= 1
        if t["remaining"] == 0:
            self._finish()
        return value
