#include "wetgrain/io/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <utility>

namespace wetgrain::io {

namespace {

// Large enough that a snapshot costs a handful of system calls, small enough not to matter.
constexpr std::size_t flush_threshold = 64 * 1024;

std::string temporary_name(const std::string& path) {
  // The pid keeps two processes writing the same result from clobbering each other's temporary.
  return path + ".tmp-" + std::to_string(static_cast<long>(::getpid()));
}

// Makes the rename itself survive a power cut. Best effort: some file systems refuse fsync on a
// directory, and by now the file's contents are already safe under one name or the other.
void sync_parent_directory(const std::string& path) {
  std::string directory = std::filesystem::path(path).parent_path().string();
  if (directory.empty()) directory = ".";
  const int fd = ::open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  (void)::fsync(fd);
  (void)::close(fd);
}

}  // namespace

AtomicFile::AtomicFile(std::string path, OnAbandon on_abandon)
    : path_(std::move(path)), temporary_path_(temporary_name(path_)), on_abandon_(on_abandon) {
  if (path_.empty()) throw std::invalid_argument("AtomicFile: empty path");
  fd_ = ::open(temporary_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd_ < 0) fail("cannot open for writing", errno);
  buffer_.reserve(flush_threshold);
}

AtomicFile::~AtomicFile() {
  if (!committed_ && on_abandon_ == OnAbandon::keep_temporary) {
    // The temporary is kept to be read, so it should hold everything written. Best effort:
    // a destructor must not throw, and the file is marked as partial by its name anyway.
    try {
      flush();
    } catch (...) {
    }
  }
  if (fd_ >= 0) (void)::close(fd_);
  if (!committed_ && on_abandon_ == OnAbandon::remove_temporary) {
    (void)::unlink(temporary_path_.c_str());
  }
}

void AtomicFile::fail(const std::string& what, int error_number) const {
  throw std::runtime_error("AtomicFile: " + what + " '" + temporary_path_ +
                           "': " + std::strerror(error_number));
}

void AtomicFile::close_after_failure() {
  // A file that lost some of its text must never be committed: later writes and commit() now
  // throw, and the destructor disposes of the temporary as for any abandoned file.
  (void)::close(std::exchange(fd_, -1));
  buffer_.clear();
}

void AtomicFile::write(std::string_view text) {
  if (committed_) throw std::logic_error("AtomicFile: write after commit to '" + path_ + "'");
  if (fd_ < 0) throw std::logic_error("AtomicFile: write to failed file '" + path_ + "'");
  buffer_.append(text.data(), text.size());
  if (buffer_.size() >= flush_threshold) flush();
}

void AtomicFile::write_all(const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t written = ::write(fd_, data, size);
    if (written < 0) {
      if (errno == EINTR) continue;
      const int error_number = errno;
      close_after_failure();
      fail("write failed on", error_number);
    }
    data += written;
    size -= static_cast<std::size_t>(written);
  }
}

void AtomicFile::flush() {
  if (fd_ < 0 || buffer_.empty()) return;
  write_all(buffer_.data(), buffer_.size());
  buffer_.clear();
}

void AtomicFile::commit() {
  if (committed_) throw std::logic_error("AtomicFile: '" + path_ + "' committed twice");
  if (fd_ < 0) throw std::logic_error("AtomicFile: commit of failed file '" + path_ + "'");
  flush();
  if (::fsync(fd_) != 0) {
    const int error_number = errno;
    close_after_failure();
    fail("fsync failed on", error_number);
  }
  const int fd = std::exchange(fd_, -1);
  // close() can report a delayed write error (NFS); a file that failed it is not a result.
  if (::close(fd) != 0) fail("close failed on", errno);
  if (::rename(temporary_path_.c_str(), path_.c_str()) != 0) {
    const int error_number = errno;
    throw std::runtime_error("AtomicFile: cannot rename '" + temporary_path_ + "' onto '" +
                             path_ + "': " + std::strerror(error_number));
  }
  committed_ = true;
  sync_parent_directory(path_);
}

void write_file_atomically(const std::string& path, const std::string& content) {
  AtomicFile file(path);
  file.write(content);
  file.commit();
}

void make_directories(const std::string& dir) {
  std::string partial;
  if (!dir.empty() && dir[0] == '/') partial = "/";
  std::size_t start = 0;
  while (start <= dir.size()) {
    const std::size_t end = std::min(dir.find('/', start), dir.size());
    const std::string piece = dir.substr(start, end - start);
    start = end + 1;
    if (piece.empty()) continue;
    partial += piece + "/";
    if (mkdir(partial.c_str(), 0755) != 0 && errno != EEXIST) {
      throw std::runtime_error("cannot create directory '" + partial + "': " + std::strerror(errno));
    }
  }
}

}  // namespace wetgrain::io
