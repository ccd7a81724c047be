// The libFuzzer entry point of one target of targets.h, chosen at compile time by
// MM_FUZZ_TARGET_NAME. A Finding or any exception other than mm::Error aborts, which libFuzzer
// reports as a crash and saves the input.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <typeinfo>

#include "tests/fuzz/targets.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  mm::fuzz::set_paths(MM_SOURCE_DIR "/assets", MM_BINARY_DIR "/fuzz-scratch");
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  static const mm::fuzz::Target* target = mm::fuzz::find_target(MM_FUZZ_TARGET_NAME);
  if (!target) {
    std::fprintf(stderr, "no fuzz target `%s`\n", MM_FUZZ_TARGET_NAME);
    std::abort();
  }
  try {
    target->run(data, size);
  } catch (const mm::fuzz::Finding& f) {
    std::fprintf(stderr, "\n==== metamorph finding (%s): %s\n", MM_FUZZ_TARGET_NAME, f.what());
    std::abort();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "\n==== metamorph finding (%s): uncaught %s: %s\n", MM_FUZZ_TARGET_NAME, typeid(e).name(), e.what());
    std::abort();
  }
  return 0;
}
