// A gzip (or zlib) stream read front to back (private to deltacast::volume).
//
// Every failure of the data is a UserError naming the file; memory is a fixed buffer.
#pragma once

#include <zlib.h>

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "posix_file.h"

namespace deltacast::detail {

// The size of one read from a file while the NRRD reader scans or inflates it.
inline constexpr std::size_t kFileChunkBytes = std::size_t{64} << 10;

// Decompresses a gzip (or zlib) stream front to back, handing out bytes at increasing positions.
class GzipStream {
 public:
  // The stream starts at offset_bytes of `file`; needed_bytes is how many decompressed bytes the
  // header describes (more are refused by finish()).
  GzipStream(const PosixFile& file, std::int64_t offset_bytes, std::int64_t needed_bytes);
  ~GzipStream();
  GzipStream(const GzipStream&) = delete;
  GzipStream& operator=(const GzipStream&) = delete;

  // Fills dst with the decompressed bytes from position pos_bytes, which must not lie before the
  // end of the previous read.
  void read_at(std::int64_t pos_bytes, std::span<std::byte> dst);

  // Reads on to the end of the file, which makes zlib check each member's length and CRC
  // trailer. Data past the header's size and bytes after the last member are refused, as soon as
  // they are met (a stream that inflates far beyond its size is not inflated in full).
  void finish();

 private:
  void check(int ret);
  void refill();
  [[noreturn]] void truncated() const;
  void pull(std::span<std::byte> dst);
  // Inflates the current member to its end into a scratch buffer; finish()'s inner loop.
  void inflate_member_to_end(std::span<std::byte> scratch);

  const PosixFile& file_;
  std::int64_t in_offset_;
  std::int64_t needed_bytes_;
  std::vector<std::byte> in_;
  z_stream z_{};
  std::int64_t pos_ = 0;
  bool input_done_ = false;
  bool ended_ = false;
};

}  // namespace deltacast::detail
