// A read-only file descriptor with positioned reads (private to deltacast::volume).
//
// Every failure is a UserError naming the path: the files read here are the user's.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace deltacast::detail {

class PosixFile {
 public:
  explicit PosixFile(std::string path);
  ~PosixFile();
  PosixFile(const PosixFile&) = delete;
  PosixFile& operator=(const PosixFile&) = delete;

  const std::string& path() const { return path_; }
  std::int64_t size_bytes() const;
  // Reads up to dst.size() bytes at offset_bytes; returns how many were read (fewer only at the
  // end of the file).
  std::size_t read_some_at(std::int64_t offset_bytes, std::span<std::byte> dst) const;
  // Reads exactly dst.size() bytes at offset_bytes or throws UserError (the file is shorter).
  void read_exact_at(std::int64_t offset_bytes, std::span<std::byte> dst) const;

 private:
  std::string path_;
  int fd_ = -1;
};

}  // namespace deltacast::detail
