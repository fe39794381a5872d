// One gtest main for every test binary. Tests draw random numbers only from generators they
// seed themselves (std::mt19937 with a literal seed), so every run is repeatable.
#include <gtest/gtest.h>

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
