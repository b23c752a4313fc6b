#pragma once
// A file that appears under its final name only once it is complete.
//
// Text goes to "<path>.tmp-<pid>"; commit() pushes it to the disk (write, fsync) and renames it
// onto <path>, which POSIX makes atomic: a reader sees either the old file or the whole new one,
// never a truncated result left by a crash, a full disk or an exception.
#include <cstddef>
#include <string>
#include <string_view>

namespace wetgrain::io {

// What happens to the temporary file when an AtomicFile is destroyed without commit().
enum class OnAbandon {
  remove_temporary,  // nothing is left behind (the default: a half file is worthless)
  keep_temporary,    // "<path>.tmp-<pid>" stays, e.g. the rows a diverged run wrote before it died
};

class AtomicFile {
 public:
  // Creates (truncates) "<path>.tmp-<pid>". Throws std::runtime_error naming it and strerror.
  explicit AtomicFile(std::string path, OnAbandon on_abandon = OnAbandon::remove_temporary);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  AtomicFile(AtomicFile&&) = delete;
  AtomicFile& operator=(AtomicFile&&) = delete;

  // Appends text (buffered). Throws std::runtime_error on a write failure, std::logic_error
  // after commit().
  void write(std::string_view text);
  // Hands the buffered text to the kernel, so that a process killed afterwards leaves it in the
  // temporary file. Not a durability guarantee (no fsync); commit() is.
  void flush();
  // Flushes, fsyncs, closes and renames onto path(). Throws std::runtime_error naming the file
  // and strerror on any failure, in which case the temporary is treated as abandoned.
  void commit();

  const std::string& path() const { return path_; }
  const std::string& temporary_path() const { return temporary_path_; }
  bool committed() const { return committed_; }

 private:
  void write_all(const char* data, std::size_t size);
  void close_after_failure();
  [[noreturn]] void fail(const std::string& what, int error_number) const;

  std::string path_;
  std::string temporary_path_;
  OnAbandon on_abandon_;
  int fd_ = -1;
  std::string buffer_;
  bool committed_ = false;
};

// The whole of `content` in one AtomicFile: after it returns the file is complete on disk.
void write_file_atomically(const std::string& path, const std::string& content);

// mkdir -p: creates `dir` and its missing parents (0755). Throws std::runtime_error naming the
// first directory that cannot be created.
void make_directories(const std::string& dir);

}  // namespace wetgrain::io
