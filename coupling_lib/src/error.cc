#include "fsi/error.hpp"

#include <cstdio>
#include <exception>
#include <new>

namespace fsi {

int run_main(const char* program, int (*body)(int, char**), int argc, char** argv) {
  try {
    return body(argc, argv);
  } catch (const InputError& e) {
    std::fprintf(stderr, "%s: error: %s\n", program, e.what());
    return 2;
  } catch (const std::bad_alloc&) {
    // The size checks before allocation estimate the big arrays only: whatever still runs out
    // ends here, as a run-time failure with one line, not an abort.
    std::fprintf(stderr,
                 "%s: error: out of memory (std::bad_alloc): the scene needs more memory than "
                 "the machine gave; coarsen it (coarsen, spacings, cell sizes)\n",
                 program);
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", program, e.what());
    return 1;
  }
}

}  // namespace fsi
