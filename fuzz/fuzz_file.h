// The calibration and trajectory readers take a path (they read the whole file and report
// "file:line"); the fuzz targets hand them the input through a scratch file of their own.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

namespace rsslam::fuzz {

// The scratch files of this process, removed when the fuzzer exits.
struct ScratchFiles {
  std::filesystem::path dir = std::filesystem::temp_directory_path();
  std::set<std::string> paths;
  ~ScratchFiles() {
    std::error_code ec;
    for (const std::string& p : paths) std::filesystem::remove(p, ec);
  }
};

// Writes `size` bytes to a per-process file `name` in the temporary folder (TMPDIR) and returns
// its path. The same path is reused for every input of a run.
inline std::string WriteScratchFile(const std::string& name, const uint8_t* data, size_t size) {
  static ScratchFiles files;  // the harness's only state: which files to clean up
  const std::string path =
      (files.dir / ("rsslam_fuzz_" + std::to_string(getpid()) + "_" + name)).string();
  files.paths.insert(path);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) std::abort();  // the harness itself failed, not the parser
  return path;
}

}  // namespace rsslam::fuzz
