// The worker tests' main: gtest's, and the slab process (slab_process.h) when the sandbox under
// test starts this binary as its child (`slabfarm_worker_tests __slab-process`), so that the
// daemon's and the sandbox's tests run slabs through a real slab process.
#include <gtest/gtest.h>

#include <string_view>

#include "slab_process.h"

int main(int argc, char** argv) {
  if (argc == 2 && std::string_view(argv[1]) == slabfarm::worker::kSlabProcessCommand)
    return slabfarm::worker::runSlabProcess();
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
