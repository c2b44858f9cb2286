#include "deltacast/nrrd.h"

#include <array>
#include <optional>
#include <sstream>
#include <string_view>
#include <utility>
#include <vector>

#include "box_runs.h"
#include "deltacast/check.h"
#include "deltacast/raw_reader.h"
#include "gzip_stream.h"
#include "posix_file.h"

namespace deltacast {

namespace {

constexpr std::int64_t kMaxHeaderBytes = std::int64_t{1} << 20;

struct HeaderText {
  std::string text;                         // up to, not including, the blank line
  std::optional<std::int64_t> data_offset;  // just past the blank line, if there is one
};

HeaderText read_header_text(const detail::PosixFile& file) {
  std::string buf;
  std::vector<std::byte> chunk(detail::kFileChunkBytes);
  std::size_t scan = 0;
  while (true) {
    for (std::size_t nl = buf.find('\n', scan); nl != std::string::npos;
         nl = buf.find('\n', scan)) {
      std::string_view line(buf.data() + scan, nl - scan);
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      if (line.empty()) return {buf.substr(0, scan), static_cast<std::int64_t>(nl + 1)};
      scan = nl + 1;
    }
    if (static_cast<std::int64_t>(buf.size()) >= kMaxHeaderBytes) {
      throw UserError(file.path() + ": no blank line ends the NRRD header within its first " +
                      std::to_string(kMaxHeaderBytes) + " bytes");
    }
    const std::size_t got = file.read_some_at(static_cast<std::int64_t>(buf.size()), chunk);
    if (got == 0) return {buf, std::nullopt};
    buf.append(reinterpret_cast<const char*>(chunk.data()), got);
    if (buf.size() >= 4 && buf.compare(0, 4, "NRRD") != 0) {
      throw UserError(file.path() +
                      ": not a NRRD file (it does not start with NRRD0001 .. NRRD0005)");
    }
  }
}

// The offset just past `lines` newlines from `offset`.
std::int64_t skip_lines(const detail::PosixFile& file, std::int64_t offset, std::int64_t lines) {
  std::vector<std::byte> chunk(detail::kFileChunkBytes);
  while (lines > 0) {
    const std::size_t got = file.read_some_at(offset, chunk);
    if (got == 0) {
      throw UserError(file.path() + ": the NRRD header's line skip passes the end of the file");
    }
    for (std::size_t i = 0; i < got; ++i) {
      if (chunk[i] == std::byte{'\n'} && --lines == 0) {
        return offset + static_cast<std::int64_t>(i) + 1;
      }
    }
    offset += static_cast<std::int64_t>(got);
  }
  return offset;
}

// The samples of a gzip NRRD lie in the decompressed stream as a raw file's lie in the file:
// `samples` places them in the stream (data_offset_bytes counts decompressed bytes), the stream
// starts at compressed_offset_bytes of the file.
std::vector<float> read_gzip_box(const RawLayout& samples, std::int64_t compressed_offset_bytes,
                                 const Box3i& box) {
  const detail::PosixFile file(samples.path);
  const std::int64_t skip = samples.data_offset_bytes;
  detail::GzipStream stream(file, compressed_offset_bytes, skip + samples.data_bytes());
  std::vector<float> values = detail::read_box_runs(
      samples.dims, samples.type, samples.byte_order, box, samples.path,
      [&](std::int64_t offset, std::span<std::byte> dst) { stream.read_at(skip + offset, dst); });
  // The box holding the last voxel also checks the stream's trailer, so a file cut just short
  // of its end is refused too.
  if (box.hi == samples.dims) stream.finish();
  return values;
}

class NrrdVolumeSource final : public VolumeSource {
 public:
  // gzip_offset_bytes: where the gzip stream starts in the file; absent for raw data.
  NrrdVolumeSource(const NrrdHeader& header, RawLayout samples,
                   std::optional<std::int64_t> gzip_offset_bytes)
      : grid_(header.grid()),
        value_range_(header.value_range),
        samples_(std::move(samples)),
        gzip_offset_bytes_(gzip_offset_bytes) {}

  GridInfo grid() const override { return grid_; }
  VolumeDescription description() const override {
    VolumeDescription d;
    d.kind = VolumeKind::Nrrd;
    d.path = samples_.path;
    d.type = samples_.type;
    d.byte_order = samples_.byte_order;
    d.gzip = gzip_offset_bytes_.has_value();
    d.value_range = value_range_;
    return d;
  }
  std::vector<float> read_box(const Box3i& box) const override {
    return gzip_offset_bytes_ ? read_gzip_box(samples_, *gzip_offset_bytes_, box)
                              : read_raw_box(samples_, box);
  }

 private:
  GridInfo grid_;
  std::optional<ValueRange> value_range_;
  RawLayout samples_;
  std::optional<std::int64_t> gzip_offset_bytes_;
};

std::string data_path_of(const std::string& header_path, const std::string& data_file) {
  if (data_file.front() == '/') return data_file;
  const std::size_t slash = header_path.find_last_of('/');
  if (slash == std::string::npos) return data_file;
  return header_path.substr(0, slash + 1) + data_file;
}

}  // namespace

std::unique_ptr<VolumeSource> open_nrrd_volume(const std::string& path) {
  const detail::PosixFile header_file(path);
  const HeaderText head = read_header_text(header_file);
  const NrrdHeader h = parse_nrrd_header(head.text, path);

  const bool detached = !h.data_file.empty();
  if (!detached && !head.data_offset) {
    throw UserError(path +
                    ": no blank line ends the NRRD header and no \"data file\" field "
                    "names detached data; a .nrrd holds its data after a blank line, a .nhdr "
                    "names its data file");
  }
  const std::string data_path = detached ? data_path_of(path, h.data_file) : path;
  const detail::PosixFile data_file(data_path);
  const std::int64_t start = skip_lines(data_file, detached ? 0 : *head.data_offset, h.line_skip);
  const std::int64_t file_bytes = data_file.size_bytes();
  const ByteOrder order = h.byte_order.value_or(ByteOrder::Little);

  if (h.encoding == NrrdEncoding::Raw) {
    RawLayout raw{data_path, h.dims, h.type, order, 0};
    const std::int64_t data_bytes = raw.data_bytes();
    const std::int64_t need = (h.byte_skip < 0 ? 0 : h.byte_skip) + data_bytes;
    if (file_bytes - start < need) {
      std::ostringstream s;
      s << data_path << ": the NRRD header claims " << need << " bytes of data (sizes " << h.dims.x
        << " " << h.dims.y << " " << h.dims.z << ", type " << scalar_type_name(h.type)
        << ", byte skip " << h.byte_skip << "), but the file holds only " << file_bytes - start
        << " bytes after the header; the file is truncated or the header is wrong";
      throw UserError(s.str());
    }
    raw.data_offset_bytes = h.byte_skip < 0 ? file_bytes - data_bytes : start + h.byte_skip;
    return std::make_unique<NrrdVolumeSource>(h, std::move(raw), std::nullopt);
  }

  if (file_bytes <= start) {
    throw UserError(data_path +
                    ": the NRRD header announces gzip data, but the file holds no "
                    "bytes after the header");
  }
  RawLayout in_stream{data_path, h.dims, h.type, order, h.byte_skip};
  {
    // Catches data that are not gzip at all when the volume is opened, not when a box is read.
    detail::GzipStream stream(data_file, start, 1);
    std::array<std::byte, 1> first{};
    stream.read_at(0, first);
  }
  return std::make_unique<NrrdVolumeSource>(h, std::move(in_stream), start);
}

}  // namespace deltacast
