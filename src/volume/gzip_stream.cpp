#include "gzip_stream.h"

#include <algorithm>
#include <new>
#include <string>

#include "deltacast/check.h"

namespace deltacast::detail {

GzipStream::GzipStream(const PosixFile& file, std::int64_t offset_bytes, std::int64_t needed_bytes)
    : file_(file), in_offset_(offset_bytes), needed_bytes_(needed_bytes), in_(kFileChunkBytes) {
  // windowBits 15 + 32: accept a gzip or a zlib header.
  const int ret = inflateInit2(&z_, 15 + 32);
  if (ret == Z_MEM_ERROR) throw std::bad_alloc();
  DELTACAST_CHECK_EQ(ret, Z_OK);
}

GzipStream::~GzipStream() {
  inflateEnd(&z_);
}

void GzipStream::read_at(std::int64_t pos_bytes, std::span<std::byte> dst) {
  DELTACAST_CHECK_GE(pos_bytes, pos_);
  std::vector<std::byte> discard;
  while (pos_ < pos_bytes) {
    discard.resize(static_cast<std::size_t>(
        std::min<std::int64_t>(pos_bytes - pos_, static_cast<std::int64_t>(kFileChunkBytes))));
    pull(discard);
  }
  pull(dst);
}

void GzipStream::inflate_member_to_end(std::span<std::byte> scratch) {
  while (!ended_) {
    if (z_.avail_in == 0 && !input_done_) refill();
    z_.next_out = reinterpret_cast<Bytef*>(scratch.data());
    z_.avail_out = static_cast<uInt>(scratch.size());
    const int ret = inflate(&z_, Z_NO_FLUSH);
    pos_ += static_cast<std::int64_t>(scratch.size() - z_.avail_out);
    if (pos_ > needed_bytes_) {
      throw UserError(file_.path() + ": the gzip data inflate to more than the " +
                      std::to_string(needed_bytes_) +
                      " bytes the NRRD header (sizes, type, byte skip) describes; the "
                      "header or the data are wrong");
    }
    if (ret == Z_BUF_ERROR && input_done_) {
      throw UserError(file_.path() +
                      ": the gzip data stop before their end (the file is "
                      "truncated)");
    }
    check(ret);
  }
}

void GzipStream::finish() {
  std::vector<std::byte> discard(kFileChunkBytes);
  while (true) {
    inflate_member_to_end(discard);
    if (z_.avail_in == 0 && !input_done_) refill();
    if (z_.avail_in == 0) return;
    // Only another gzip member may follow one.
    const bool member = z_.next_in[0] == 0x1f && (z_.avail_in < 2 || z_.next_in[1] == 0x8b);
    if (!member) {
      const std::int64_t after = file_.size_bytes() - (in_offset_ - z_.avail_in);
      throw UserError(file_.path() + ": " + std::to_string(after) +
                      " bytes after the end of the gzip data are not gzip data; re-export the "
                      "volume without them");
    }
    inflateReset(&z_);
    ended_ = false;
  }
}

void GzipStream::check(int ret) {
  if (ret == Z_STREAM_END) {
    ended_ = true;
  } else if (ret == Z_MEM_ERROR) {
    throw std::bad_alloc();
  } else if (ret != Z_OK && ret != Z_BUF_ERROR) {
    throw UserError(file_.path() + ": the gzip data are damaged (zlib: " +
                    (z_.msg ? std::string(z_.msg) : std::to_string(ret)) +
                    "); re-export the volume");
  }
}

void GzipStream::refill() {
  const std::size_t got = file_.read_some_at(in_offset_, in_);
  in_offset_ += static_cast<std::int64_t>(got);
  input_done_ = got == 0;
  z_.next_in = reinterpret_cast<Bytef*>(in_.data());
  z_.avail_in = static_cast<uInt>(got);
}

void GzipStream::truncated() const {
  throw UserError(file_.path() + ": the gzip data end after " + std::to_string(pos_) +
                  " decompressed bytes, but the NRRD header (sizes, type, byte skip) needs " +
                  std::to_string(needed_bytes_) + "; the file is truncated");
}

void GzipStream::pull(std::span<std::byte> dst) {
  std::byte* out = dst.data();
  std::size_t n = dst.size();
  while (n > 0) {
    if (z_.avail_in == 0 && !input_done_) refill();
    if (ended_) {
      // A gzip file may hold several members one after another.
      if (z_.avail_in == 0) truncated();
      inflateReset(&z_);
      ended_ = false;
    }
    const auto chunk = static_cast<uInt>(std::min<std::size_t>(n, std::size_t{1} << 30));
    z_.next_out = reinterpret_cast<Bytef*>(out);
    z_.avail_out = chunk;
    const int ret = inflate(&z_, Z_NO_FLUSH);
    const std::size_t produced = chunk - z_.avail_out;
    out += produced;
    n -= produced;
    pos_ += static_cast<std::int64_t>(produced);
    if (ret == Z_BUF_ERROR && input_done_) truncated();
    check(ret);
  }
}

}  // namespace deltacast::detail
