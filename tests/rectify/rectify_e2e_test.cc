#include <gtest/gtest.h>
TEST(RectifyE2E, Placeholder) {}
