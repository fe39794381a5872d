// Fuzzes ParseTimesTxt (times.txt): any input must parse or raise InputError.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "rsslam/io/dataset_lists.h"
#include "rsslam/util/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    rsslam::ParseTimesTxt(in, "times.txt");
  } catch (const rsslam::InputError&) {
  }
  return 0;
}
