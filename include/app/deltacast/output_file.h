// Output files that appear whole or not at all, and never through what is not deltacast's own.
//
// An OutputFile is written as an unnamed file in its target's folder (O_TMPFILE), so a process
// that ends in any way before commit(), SIGKILL included, leaves nothing behind. commit() links
// it under the target's name when nothing has that name (linkat never replaces a name), and
// otherwise under a new random name beside the target (a symlink or any other file planted there
// only makes it draw another), renamed onto the target, which must then be a regular file, and
// otherwise the temporary is removed. On a file system
// without unnamed files the temporary is made under its random name from the start, with
// O_CREAT | O_EXCL | O_NOFOLLOW.
//
// While a named temporary exists its name is registered with the SIGINT/SIGTERM handler that
// install_signal_cleanup() sets up, which removes it (and the registered folders a run made, when
// they are empty) before the process ends by the signal.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace deltacast {

class OutputFile {
 public:
  // Creates the temporary (unnamed where the file system allows); throws
  // UserError("cannot write PATH: reason").
  explicit OutputFile(std::string path);
  ~OutputFile();  // removes the temporary unless committed
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  const std::string& path() const { return path_; }
  // The temporary's name: empty while the file is unnamed, and after a commit() that linked it
  // straight onto path().
  const std::string& temp_path() const { return temp_; }

  // Writes at the current position and moves it on; throws UserError naming path().
  void write(std::span<const std::byte> bytes);
  void write(const std::string& text);
  std::uint64_t position() const { return position_; }
  void seek(std::uint64_t position) { position_ = position; }

  // Closes the file and renames it onto path(); throws UserError when that fails or path() has
  // become something other than a regular file in the meantime.
  void commit();

 private:
  void open_named_temporary(int flags);
  bool link_unnamed_file(const std::string& name);
  void name_unnamed_file();

  std::string path_, temp_;
  int fd_ = -1;
  int slot_ = -1;
  std::uint64_t position_ = 0;
};

// The name of an output's temporary (folder, a dot, at most 200 bytes of the file name, ".tmp.",
// then `random`): short enough for any file name that is itself within NAME_MAX.
std::string temp_name_for(const std::string& path, const std::string& random);

// Blocks SIGINT/SIGTERM in the calling thread, so that threads it starts (the MPI library's) never
// take them. Call first thing in main, before MPI_Init.
void block_terminating_signals();

// Installs the SIGINT/SIGTERM handler and unblocks the signals in the calling thread, the one that
// writes the outputs (render threads, which it starts later, live only while no output is open),
// so the handler never runs while another thread makes a temporary. The handler removes every
// registered temporary and folder, then ends the process by the same signal (so the exit status
// says which). Call once, after MPI_Init.
void install_signal_cleanup();

// Registers a folder made for this run, removed by the signal handler if it is empty by then.
// Folders are removed in the order given, so register the deepest first.
void register_created_folder(const std::string& path);

}  // namespace deltacast
