#include "rsslam/util/spill_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <system_error>

namespace rsslam {

SpillFile::SpillFile(std::string dir) : dir_(std::move(dir)) {}

SpillFile::~SpillFile() {
  if (fd_ >= 0) ::close(fd_);
}

bool SpillFile::Open() {
  if (fd_ >= 0) return true;
  std::error_code ec;
  const std::filesystem::path dir =
      dir_.empty() ? std::filesystem::temp_directory_path(ec) : std::filesystem::path(dir_);
  if (ec) {
    error_ = "no temporary folder: " + ec.message();
    return false;
  }
  std::string name = (dir / "rsslam-spill-XXXXXX").string();
  const int fd = ::mkstemp(name.data());
  if (fd < 0) {
    error_ = "cannot make a file in " + dir.string() + ": " + std::strerror(errno);
    return false;
  }
  ::unlink(name.c_str());  // anonymous from now on: freed when the descriptor is closed
  fd_ = fd;
  return true;
}

namespace {

// pwrite / pread until all `bytes` are done (both may do less at a time); false on an error, or
// a read that meets the end of the file (errno is then 0).
template <class Io, class Byte>
bool Transfer(Io io, int fd, Byte* data, size_t bytes, uint64_t offset) {
  size_t done = 0;
  while (done < bytes) {
    errno = 0;
    const ssize_t n = io(fd, data + done, bytes - done, static_cast<off_t>(offset + done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<size_t>(n);
  }
  return true;
}

}  // namespace

std::optional<SpillFile::Block> SpillFile::Append(const std::vector<uint8_t>& data) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!Open()) return std::nullopt;
  const Block block{end_, data.size()};
  if (!Transfer(::pwrite, fd_, data.data(), data.size(), block.offset)) {
    // The partly written bytes lie beyond end_ and are overwritten by the next block.
    error_ = std::string("cannot write the spill file: ") + std::strerror(errno);
    return std::nullopt;
  }
  end_ += data.size();
  live_ += data.size();
  return block;
}

std::vector<uint8_t> SpillFile::Read(const Block& block) const {
  int fd;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    fd = fd_;
  }
  std::vector<uint8_t> data(block.bytes);
  if (!Transfer(::pread, fd, data.data(), data.size(), block.offset)) {
    throw std::runtime_error(std::string("cannot read the spill file back: ") +
                             (errno != 0 ? std::strerror(errno) : "it is shorter than written"));
  }
  return data;
}

void SpillFile::Release(const Block& block) {
  std::lock_guard<std::mutex> lock(mutex_);
  live_ -= std::min(live_, block.bytes);
  if (fd_ < 0 || block.bytes == 0) return;
  // Best effort: a file system without hole punching keeps the space until the file is closed.
  (void)::fallocate(fd_, FALLOC_FL_PUNCH_HOLE | FALLOC_FL_KEEP_SIZE,
                    static_cast<off_t>(block.offset), static_cast<off_t>(block.bytes));
}

uint64_t SpillFile::live_bytes() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return live_;
}

std::string SpillFile::error() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return error_;
}

}  // namespace rsslam
