// An anonymous file that blocks of bytes are appended to and read back from, so that what a long
// run keeps but seldom reads can live on disk instead of in memory. The file is made at the first
// Append and unlinked at once: nothing is left behind however the process ends.
//
// One writer (Append, Release) and any number of readers at a time: a block, once appended, is
// immutable until it is released.
#pragma once

#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace rsslam {

class SpillFile {
 public:
  struct Block {
    uint64_t offset = 0;
    uint64_t bytes = 0;
  };

  // In folder `dir` (empty: the system's temporary folder).
  explicit SpillFile(std::string dir = "");
  ~SpillFile();
  SpillFile(const SpillFile&) = delete;
  SpillFile& operator=(const SpillFile&) = delete;

  // Nullopt when the file cannot be made or written (a full disk, a folder that is not
  // writable): error() says why, and the caller keeps its data in memory.
  std::optional<Block> Append(const std::vector<uint8_t>& data);
  // The block's bytes; throws std::runtime_error when they cannot be read back.
  std::vector<uint8_t> Read(const Block& block) const;
  // The block is no longer needed: its disk space is given back where the file system can.
  void Release(const Block& block);

  uint64_t live_bytes() const;  // appended and not released
  std::string error() const;    // of the last failed Append ("" if none)

 private:
  bool Open();  // under mutex_

  const std::string dir_;
  mutable std::mutex mutex_;
  int fd_ = -1;
  uint64_t end_ = 0;  // where the next block goes
  uint64_t live_ = 0;
  std::string error_;
};

}  // namespace rsslam
