// Deliberately forbidden: allocates from the heap. Built only by check_heap_guard.sh, which
// expects the build to fail; if it ever links, the heap guard is broken.
#include <cstdlib>

extern "C" volatile void* heap_probe_sink;
volatile void* heap_probe_sink;

int main() {
  heap_probe_sink = std::malloc(16);
  for (;;) {
  }
}
