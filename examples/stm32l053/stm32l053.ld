/* STM32L053x8: 64 KB flash at 0x08000000, 8 KB SRAM at 0x20000000 (RM0367 section 2.2).
 *
 * Layout: vector table first in flash (the core fetches SP and the reset vector from address 0,
 * aliased to flash at boot), code and constants, then the initial values of .data, copied to RAM
 * by the reset handler. RAM holds .data, .bss and, growing down from its top, the stack. There
 * is no heap section: nothing may allocate (the build checks that malloc is absent). */

ENTRY(Reset_Handler)

MEMORY
{
  FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 64K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 8K
}

_estack = ORIGIN(RAM) + LENGTH(RAM);
/* Room the link must leave free for the stack: the build fails if .data + .bss grow into it. */
_min_stack_size = 1024;

SECTIONS
{
  .isr_vector : ALIGN(4)
  {
    KEEP(*(.isr_vector))
  } > FLASH

  .text : ALIGN(4)
  {
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
  } > FLASH

  /* Unwind tables: empty with -fno-exceptions, kept in case a library carries some. */
  .ARM.exidx : ALIGN(4)
  {
    *(.ARM.exidx* .gnu.linkonce.armexidx.*)
  } > FLASH

  /* Constructors of namespace-scope objects (the firmware should have none; run if present). */
  .init_array : ALIGN(4)
  {
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > FLASH

  .data : ALIGN(4)
  {
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end = .;
  } > RAM AT > FLASH
  __data_load = LOADADDR(.data);

  .bss (NOLOAD) : ALIGN(4)
  {
    __bss_start = .;
    *(.bss .bss.* COMMON)
    . = ALIGN(4);
    __bss_end = .;
  } > RAM

  .stack_reserve (NOLOAD) : ALIGN(8)
  {
    . = . + _min_stack_size;
  } > RAM

  /DISCARD/ : { *(.comment) *(.ARM.attributes) }
}
