// A user's program: one include, the public names, no knowledge of how microkf is built.
// Shared by the three consumption tests (find_package, add_subdirectory, plain -I include).
#include <microkf/microkf.hpp>

int main() {
  microkf::clear_overflow_flag();
  const bool ok = microkf::version_major >= 0 && !microkf::overflow_flag();
  return ok ? 0 : 1;
}
