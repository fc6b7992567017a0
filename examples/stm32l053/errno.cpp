// errno for newlib's libm on a single-threaded firmware.
//
// newlib's math functions report domain and range errors through errno, which newlib keeps in
// its per-thread reentrancy structure (impure_data, 96 bytes of RAM plus its initial image in
// flash). One core and no threads need only the int: defining __errno here keeps that
// structure out of the image. Nothing in the firmware reads errno.
extern "C" int* __errno() {
  static int value = 0;
  return &value;
}
