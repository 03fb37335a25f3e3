// Shared test main: quiet progress output so test logs stay readable.
#include <gtest/gtest.h>

#include "pdm/common/progress.h"

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  pdm::Progress::set_quiet(true);
  return RUN_ALL_TESTS();
}
