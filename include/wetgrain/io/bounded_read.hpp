#pragma once
// Reading a user's input file whole, with a bound: a device (/dev/zero), a pipe, a directory or a
// file larger than the bound is refused at once, so that a wrong path can never read without end.
#include <cstddef>
#include <stdexcept>
#include <string>

namespace wetgrain::io {

// What was wrong with an input file; what() is one line naming the file.
class InputFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The whole content of the regular file at `path` (`what`, e.g. "scene file", names it in the
// message). Throws InputFileError when it cannot be opened, is not a regular file, or holds more
// than `max_bytes`. Never blocks on a FIFO (opened non-blocking) and never reads past the bound.
std::string read_bounded_file(const std::string& path, std::size_t max_bytes, const std::string& what);

// The first byte of `text` that is a control character (below 0x20 other than tab, line feed and
// carriage return, or DEL), or std::string::npos. Such bytes (a NUL in a title) would be copied
// raw into outputs; every reader of user text refuses them.
std::size_t find_control_character(const std::string& text);
// "NUL (0x00)", "0x1b", ... for messages.
std::string describe_byte(unsigned char byte);

}  // namespace wetgrain::io
