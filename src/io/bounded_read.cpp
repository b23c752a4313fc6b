#include "wetgrain/io/bounded_read.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace wetgrain::io {

std::string read_bounded_file(const std::string& path, std::size_t max_bytes, const std::string& what) {
  if (path.empty()) throw InputFileError("empty path; expected the name of a " + what);
  // O_NONBLOCK: opening a FIFO for reading must not wait for a writer; it is refused below anyway.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) {
    throw InputFileError(path + ": cannot open the " + what + " (" + std::strerror(errno) + ")");
  }
  struct FdCloser {
    int fd;
    ~FdCloser() { (void)::close(fd); }
  } closer{fd};
  struct stat st;
  if (::fstat(fd, &st) != 0) {
    throw InputFileError(path + ": cannot stat the " + what + " (" + std::strerror(errno) + ")");
  }
  if (!S_ISREG(st.st_mode)) {
    const char* kind = S_ISDIR(st.st_mode)                            ? "a directory"
                       : S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode) ? "a device"
                       : S_ISFIFO(st.st_mode)                         ? "a pipe"
                                                                      : "not a regular file";
    throw InputFileError(path + ": is " + std::string(kind) + "; expected a " + what + " (a regular file)");
  }
  auto too_large = [&]() {
    return InputFileError(path + ": the " + what + " is larger than " + std::to_string(max_bytes) +
                          " bytes; expected a " + what + " of at most that size");
  };
  if (static_cast<unsigned long long>(st.st_size) > max_bytes) throw too_large();
  // Clear O_NONBLOCK for the reads (harmless on a regular file, but keep the semantics plain).
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags >= 0) (void)::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
  std::string content;
  content.reserve(static_cast<std::size_t>(st.st_size));
  char buffer[65536];
  for (;;) {
    const ssize_t got = ::read(fd, buffer, sizeof buffer);
    if (got < 0) {
      if (errno == EINTR) continue;
      throw InputFileError(path + ": cannot read the " + what + " (" + std::strerror(errno) + ")");
    }
    if (got == 0) break;
    // A file that grows while it is read (or a /proc file whose size says 0) is bounded here.
    if (content.size() + static_cast<std::size_t>(got) > max_bytes) throw too_large();
    content.append(buffer, static_cast<std::size_t>(got));
  }
  return content;
}

std::size_t find_control_character(const std::string& text) {
  for (std::size_t k = 0; k < text.size(); ++k) {
    const unsigned char c = static_cast<unsigned char>(text[k]);
    if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7f) return k;
  }
  return std::string::npos;
}

std::string describe_byte(unsigned char byte) {
  char hex[8];
  std::snprintf(hex, sizeof hex, "0x%02x", byte);
  if (byte == 0) return std::string("NUL (") + hex + ")";
  return std::string("control character ") + hex;
}

}  // namespace wetgrain::io
