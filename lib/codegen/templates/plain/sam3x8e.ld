/* SAM3X8E: 512 KB flash at 0x80000, 96 KB SRAM at 0x20070000 (SRAM0 + SRAM1 contiguous). */
MEMORY {
  FLASH (rx) : ORIGIN = 0x00080000, LENGTH = 512K
  RAM (rwx)  : ORIGIN = 0x20070000, LENGTH = 96K
}
_estack = ORIGIN(RAM) + LENGTH(RAM);
SECTIONS {
  .text : { KEEP(*(.isr_vector)) *(.text*) *(.rodata*) . = ALIGN(4); } > FLASH
  .ARM.exidx : { *(.ARM.exidx*) } > FLASH
  _sidata = LOADADDR(.data);
  .data : { _sdata = .; *(.data*) . = ALIGN(4); _edata = .; } > RAM AT > FLASH
  .bss : { _sbss = .; *(.bss*) *(COMMON) . = ALIGN(4); _ebss = .; } > RAM
}
