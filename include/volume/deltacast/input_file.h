// Opening the user's input files without hanging on what is not a file.
//
// A FIFO with no writer blocks open() for ever, and a device can stream without end, so an input
// is opened with O_NONBLOCK and refused unless fstat() says it is a regular file (a link to one is
// followed). Every failure is a UserError naming the path.
#pragma once

#include <string>

namespace deltacast {

// A read-only descriptor of the regular file at `path` (blocking reads again), or -1 with
// `*why` set to the reason ("cannot open it (No such file or directory)", "it is a FIFO, not a
// regular file").
int open_regular_file(const std::string& path, std::string* why);

// What a file of this st_mode is, for messages: "a FIFO", "a symbolic link", "a folder", ...
const char* file_kind_name(unsigned st_mode);

// The whole of a regular file; throws UserError("WHAT PATH: reason; give a ...").
std::string read_regular_file(const std::string& path, const std::string& what);

}  // namespace deltacast
