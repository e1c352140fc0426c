// Atomic file replacement: temp file in the target's directory + fsync + rename + directory fsync.
#include "atomic_file.hpp"

#include <atomic>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include <fcntl.h>
#include <unistd.h>

namespace stratum::driver {

namespace {

std::string system_message(int err) {
  return std::strerror(err);
}

std::filesystem::path directory_of(const std::filesystem::path& target) {
  auto dir = target.parent_path();
  return dir.empty() ? std::filesystem::path(".") : dir;
}

void fsync_path(const std::filesystem::path& p, bool directory) {
  int fd = ::open(p.c_str(), directory ? (O_RDONLY | O_DIRECTORY) : O_RDONLY);
  if (fd < 0)
    throw std::runtime_error("cannot open " + p.string() + " to sync it: " + system_message(errno));
  if (::fsync(fd) != 0) {
    int err = errno;
    ::close(fd);
    // Some filesystems (e.g. certain FUSE mounts) refuse fsync on directories; the data itself was
    // synced, so only a failure on a regular file is an error.
    if (directory && (err == EINVAL || err == ENOTSUP))
      return;
    throw std::runtime_error("cannot sync " + p.string() + ": " + system_message(err));
  }
  ::close(fd);
}

void commit(const std::filesystem::path& temp, const std::filesystem::path& target) {
  fsync_path(temp, false);
  if (::rename(temp.c_str(), target.c_str()) != 0) {
    int err = errno;
    ::unlink(temp.c_str());
    throw std::runtime_error("cannot rename " + temp.string() + " to " + target.string() + ": " +
                             system_message(err));
  }
  fsync_path(directory_of(target), true);
}

} // namespace

std::filesystem::path temporary_path_for(const std::filesystem::path& target) {
  static std::atomic<unsigned long> counter{0};
  // Built piecewise: GCC 12 gives a false -Wrestrict on a chain of string '+' here.
  std::string name(".");
  name += target.filename().string();
  name += ".tmp";
  name += std::to_string(::getpid());
  name += '.';
  name += std::to_string(counter++);
  return directory_of(target) / name;
}

void write_file_atomically(const std::filesystem::path& target, std::string_view contents) {
  const auto temp = temporary_path_for(target);
  int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0)
    throw std::runtime_error("cannot write " + target.string() + ": cannot create " +
                             temp.string() + ": " + system_message(errno));
  const char* p = contents.data();
  std::size_t left = contents.size();
  while (left > 0) {
    ssize_t n = ::write(fd, p, left);
    if (n < 0 && errno == EINTR)
      continue;
    if (n < 0) {
      int err = errno;
      ::close(fd);
      ::unlink(temp.c_str());
      throw std::runtime_error("cannot write " + target.string() + ": " + system_message(err));
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    int err = errno;
    ::unlink(temp.c_str());
    throw std::runtime_error("cannot write " + target.string() + ": " + system_message(err));
  }
  if (::rename(temp.c_str(), target.c_str()) != 0) {
    int err = errno;
    ::unlink(temp.c_str());
    throw std::runtime_error("cannot rename " + temp.string() + " to " + target.string() + ": " +
                             system_message(err));
  }
  fsync_path(directory_of(target), true);
}

void write_file_atomically(const std::filesystem::path& target,
                           const std::function<void(const std::filesystem::path& temp)>& write_to) {
  const auto temp = temporary_path_for(target);
  try {
    write_to(temp);
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(temp, ec);
    throw;
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(temp, ec))
    throw std::runtime_error("cannot write " + target.string() + ": the writer produced no file");
  commit(temp, target);
}

} // namespace stratum::driver
