#include "deltacast/nrrd.h"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <map>
#include <new>
#include <set>
#include <sstream>
#include <string_view>
#include <utility>
#include <vector>

#include "box_runs.h"
#include "deltacast/check.h"
#include "deltacast/quote.h"
#include "deltacast/raw_reader.h"
#include "deltacast/text_fields.h"
#include "deltacast/volume_spec.h"
#include "posix_file.h"

namespace deltacast {

namespace {

constexpr std::int64_t kMaxHeaderBytes = std::int64_t{1} << 20;
constexpr std::size_t kChunkBytes = std::size_t{64} << 10;

constexpr const char* kAcceptedFields =
    "accepted fields: dimension, type, sizes, endian, encoding, spacings, space directions, "
    "space origin, space, space dimension, min, max, data file, line skip, byte skip, and the "
    "descriptive content, kinds, centers, labels, units, space units, thicknesses, axis mins, "
    "axis maxs, measurement frame, sample units, old min, old max";

const std::set<std::string, std::less<>> kIgnoredFields = {
    "content",      "kinds",       "centers",   "labels",     "units",
    "space units",  "thicknesses", "axis mins", "axis maxs",  "measurement frame",
    "sample units", "old min",     "old max",   "block size", "number",
    "space"};

[[noreturn]] void refuse_field(const std::string& source, std::string_view name,
                               std::string_view value, const std::string& accepted) {
  throw UserError(source + ": NRRD field " +
                  quote_input(std::string(name) + ": " + std::string(value)) + " cannot be read; " +
                  accepted);
}

std::string lowered(std::string_view s) {
  std::string r(s);
  std::transform(r.begin(), r.end(), r.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return r;
}

std::optional<ScalarType> nrrd_type(std::string_view s) {
  static const std::map<std::string, ScalarType, std::less<>> kTypes = {
      {"signed char", ScalarType::Int8},
      {"int8", ScalarType::Int8},
      {"int8_t", ScalarType::Int8},
      {"uchar", ScalarType::UInt8},
      {"unsigned char", ScalarType::UInt8},
      {"uint8", ScalarType::UInt8},
      {"uint8_t", ScalarType::UInt8},
      {"short", ScalarType::Int16},
      {"short int", ScalarType::Int16},
      {"signed short", ScalarType::Int16},
      {"signed short int", ScalarType::Int16},
      {"int16", ScalarType::Int16},
      {"int16_t", ScalarType::Int16},
      {"ushort", ScalarType::UInt16},
      {"unsigned short", ScalarType::UInt16},
      {"unsigned short int", ScalarType::UInt16},
      {"uint16", ScalarType::UInt16},
      {"uint16_t", ScalarType::UInt16},
      {"int", ScalarType::Int32},
      {"signed int", ScalarType::Int32},
      {"int32", ScalarType::Int32},
      {"int32_t", ScalarType::Int32},
      {"uint", ScalarType::UInt32},
      {"unsigned int", ScalarType::UInt32},
      {"uint32", ScalarType::UInt32},
      {"uint32_t", ScalarType::UInt32},
      {"float", ScalarType::Float32},
      {"double", ScalarType::Float64},
  };
  const auto it = kTypes.find(s);
  if (it == kTypes.end()) return std::nullopt;
  return it->second;
}

// Per-axis vectors "(1,0,0) (0,1,0) none": each "(...)" group or bare word is one token.
std::vector<std::string_view> split_vectors(std::string_view s) {
  std::vector<std::string_view> tokens;
  std::size_t i = 0;
  while (i < s.size()) {
    if (s[i] == ' ' || s[i] == '\t') {
      ++i;
      continue;
    }
    std::size_t j = i;
    if (s[i] == '(') {
      j = s.find(')', i);
      j = j == std::string_view::npos ? s.size() : j + 1;
    } else {
      while (j < s.size() && s[j] != ' ' && s[j] != '\t') ++j;
    }
    tokens.push_back(s.substr(i, j - i));
    i = j;
  }
  return tokens;
}

// "(x,y,z)" with finite components, or nothing.
std::optional<glm::dvec3> parse_vector(std::string_view s) {
  if (s.size() < 2 || s.front() != '(' || s.back() != ')') return std::nullopt;
  const auto parts = detail::split(s.substr(1, s.size() - 2), ',');
  if (parts.size() != 3) return std::nullopt;
  glm::dvec3 v(0.0);
  for (int a = 0; a < 3; ++a) {
    const auto x = detail::parse_number(parts[static_cast<std::size_t>(a)]);
    if (!x || !std::isfinite(*x)) return std::nullopt;
    v[a] = *x;
  }
  return v;
}

bool is_spacing(double v) {
  return is_voxel_spacing(v);
}

struct HeaderText {
  std::string text;                         // up to, not including, the blank line
  std::optional<std::int64_t> data_offset;  // just past the blank line, if there is one
};

HeaderText read_header_text(const detail::PosixFile& file) {
  std::string buf;
  std::vector<std::byte> chunk(kChunkBytes);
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
  std::vector<std::byte> chunk(kChunkBytes);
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

// Decompresses a gzip (or zlib) stream front to back, handing out bytes at increasing positions.
class GzipStream {
 public:
  GzipStream(const detail::PosixFile& file, std::int64_t offset_bytes, std::int64_t needed_bytes)
      : file_(file), in_offset_(offset_bytes), needed_bytes_(needed_bytes), in_(kChunkBytes) {
    // windowBits 15 + 32: accept a gzip or a zlib header.
    const int ret = inflateInit2(&z_, 15 + 32);
    if (ret == Z_MEM_ERROR) throw std::bad_alloc();
    DELTACAST_CHECK_EQ(ret, Z_OK);
  }
  ~GzipStream() { inflateEnd(&z_); }
  GzipStream(const GzipStream&) = delete;
  GzipStream& operator=(const GzipStream&) = delete;

  // Fills dst with the decompressed bytes from position pos_bytes, which must not lie before the
  // end of the previous read.
  void read_at(std::int64_t pos_bytes, std::span<std::byte> dst) {
    DELTACAST_CHECK_GE(pos_bytes, pos_);
    std::vector<std::byte> discard;
    while (pos_ < pos_bytes) {
      discard.resize(static_cast<std::size_t>(
          std::min<std::int64_t>(pos_bytes - pos_, static_cast<std::int64_t>(kChunkBytes))));
      pull(discard);
    }
    pull(dst);
  }

  // Reads on to the end of the file, which makes zlib check each member's length and CRC
  // trailer. Data past the header's size and bytes after the last member are refused, as soon as
  // they are met (a stream that inflates far beyond its size is not inflated in full).
  void finish() {
    std::vector<std::byte> discard(kChunkBytes);
    while (true) {
      while (!ended_) {
        if (z_.avail_in == 0 && !input_done_) refill();
        z_.next_out = reinterpret_cast<Bytef*>(discard.data());
        z_.avail_out = static_cast<uInt>(discard.size());
        const int ret = inflate(&z_, Z_NO_FLUSH);
        pos_ += static_cast<std::int64_t>(discard.size() - z_.avail_out);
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

 private:
  void check(int ret) {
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

  void refill() {
    const std::size_t got = file_.read_some_at(in_offset_, in_);
    in_offset_ += static_cast<std::int64_t>(got);
    input_done_ = got == 0;
    z_.next_in = reinterpret_cast<Bytef*>(in_.data());
    z_.avail_in = static_cast<uInt>(got);
  }

  [[noreturn]] void truncated() const {
    throw UserError(file_.path() + ": the gzip data end after " + std::to_string(pos_) +
                    " decompressed bytes, but the NRRD header (sizes, type, byte skip) needs " +
                    std::to_string(needed_bytes_) + "; the file is truncated");
  }

  void pull(std::span<std::byte> dst) {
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

  const detail::PosixFile& file_;
  std::int64_t in_offset_;
  std::int64_t needed_bytes_;
  std::vector<std::byte> in_;
  z_stream z_{};
  std::int64_t pos_ = 0;
  bool input_done_ = false;
  bool ended_ = false;
};

struct GzipLayout {
  std::string path;
  glm::ivec3 dims{0};
  ScalarType type = ScalarType::UInt8;
  ByteOrder byte_order = ByteOrder::Little;
  std::int64_t compressed_offset_bytes = 0;
  std::int64_t skip_bytes = 0;  // decompressed bytes before the first sample
};

std::vector<float> read_gzip_box(const GzipLayout& g, const Box3i& box) {
  const detail::PosixFile file(g.path);
  const std::int64_t data_bytes = std::int64_t{g.dims.x} * g.dims.y * g.dims.z *
                                  static_cast<std::int64_t>(scalar_size_bytes(g.type));
  GzipStream stream(file, g.compressed_offset_bytes, g.skip_bytes + data_bytes);
  std::vector<float> values =
      detail::read_box_runs(g.dims, g.type, g.byte_order, box, g.path,
                            [&](std::int64_t offset, std::span<std::byte> dst) {
                              stream.read_at(g.skip_bytes + offset, dst);
                            });
  // The box holding the last voxel also checks the stream's trailer, so a file cut just short
  // of its end is refused too.
  if (box.hi == g.dims) stream.finish();
  return values;
}

class NrrdVolumeSource final : public VolumeSource {
 public:
  NrrdVolumeSource(const NrrdHeader& header, RawLayout raw)
      : grid_(header.grid()), value_range_(header.value_range), raw_(std::move(raw)) {}
  NrrdVolumeSource(const NrrdHeader& header, GzipLayout gzip)
      : grid_(header.grid()), value_range_(header.value_range), gzip_(std::move(gzip)) {}

  GridInfo grid() const override { return grid_; }
  VolumeDescription description() const override {
    VolumeDescription d;
    d.kind = VolumeKind::Nrrd;
    d.path = raw_ ? raw_->path : gzip_->path;
    d.type = raw_ ? raw_->type : gzip_->type;
    d.byte_order = raw_ ? raw_->byte_order : gzip_->byte_order;
    d.gzip = gzip_.has_value();
    d.value_range = value_range_;
    return d;
  }
  std::vector<float> read_box(const Box3i& box) const override {
    return raw_ ? read_raw_box(*raw_, box) : read_gzip_box(*gzip_, box);
  }

 private:
  GridInfo grid_;
  std::optional<ValueRange> value_range_;
  std::optional<RawLayout> raw_;
  std::optional<GzipLayout> gzip_;
};

std::string data_path_of(const std::string& header_path, const std::string& data_file) {
  if (data_file.front() == '/') return data_file;
  const std::size_t slash = header_path.find_last_of('/');
  if (slash == std::string::npos) return data_file;
  return header_path.substr(0, slash + 1) + data_file;
}

}  // namespace

GridInfo NrrdHeader::grid() const {
  const glm::vec3 origin = space_origin ? *space_origin - 0.5f * spacing : glm::vec3(0.0f);
  return {dims, origin, spacing};
}

NrrdHeader parse_nrrd_header(const std::string& text, const std::string& source_name) {
  const std::string& src = source_name;
  auto lines = detail::split(text, '\n');
  for (auto& l : lines) {
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
  }
  const std::string_view magic = lines.empty() ? std::string_view() : lines.front();
  if (magic.size() != 8 || magic.substr(0, 7) != "NRRD000" || magic[7] < '1' || magic[7] > '5') {
    throw UserError(src + ": not a NRRD file (its first line is " + quote_input(magic, 40) +
                    ", not NRRD0001 .. NRRD0005)");
  }

  std::map<std::string, std::string, std::less<>> fields;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const std::string_view line = lines[i];
    if (line.empty()) break;
    if (line.front() == '#') continue;
    const std::size_t colon = line.find(':');
    if (colon == std::string_view::npos) {
      throw UserError(src + ": NRRD header line " + quote_input(line, 60) +
                      " is neither \"field: value\", \"key:=value\" nor a # comment");
    }
    if (colon + 1 < line.size() && line[colon + 1] == '=') continue;  // key:=value
    std::string name = lowered(detail::trimmed(line.substr(0, colon)));
    const std::string value(detail::trimmed(line.substr(colon + 1)));
    static const std::map<std::string, std::string, std::less<>> kAliases = {
        {"centerings", "centers"}, {"datafile", "data file"},   {"lineskip", "line skip"},
        {"byteskip", "byte skip"}, {"blocksize", "block size"}, {"oldmin", "old min"},
        {"oldmax", "old max"},     {"axismins", "axis mins"},   {"axismaxs", "axis maxs"}};
    if (const auto a = kAliases.find(name); a != kAliases.end()) name = a->second;
    if (!fields.emplace(name, value).second) {
      throw UserError(src + ": NRRD field " + quote_input(name) + " is given twice; give it once");
    }
  }
  const auto field = [&](std::string_view name) -> const std::string* {
    const auto it = fields.find(name);
    return it == fields.end() ? nullptr : &it->second;
  };
  const auto required = [&](std::string_view name) -> const std::string& {
    const std::string* v = field(name);
    if (!v) {
      throw UserError(src + ": the NRRD header has no \"" + std::string(name) +
                      "\" field; it needs dimension, type, sizes and encoding (and endian for "
                      "types wider than a byte)");
    }
    return *v;
  };

  for (const auto& [name, value] : fields) {
    static const std::set<std::string, std::less<>> kRead = {
        "dimension",        "type",         "sizes",           "endian", "encoding", "spacings",
        "space directions", "space origin", "space dimension", "min",    "max",      "data file",
        "line skip",        "byte skip"};
    if (!kRead.contains(name) && !kIgnoredFields.contains(name)) {
      throw UserError(src + ": unknown NRRD field " + quote_input(name) + "; " + kAcceptedFields);
    }
  }

  NrrdHeader h;
  const std::string& dimension_text = required("dimension");
  const auto dimension = detail::parse_int(dimension_text);
  if (!dimension || (*dimension != 3 && *dimension != 4)) {
    refuse_field(src, "dimension", dimension_text,
                 "deltacast reads scalar 3D volumes: dimension 3, or 4 with a first axis of size "
                 "1");
  }
  const auto axes = static_cast<std::size_t>(*dimension);
  const std::size_t first = axes - 3;  // index of the x axis among the NRRD axes

  const std::string& type_text = required("type");
  const auto type = nrrd_type(type_text);
  if (!type) {
    refuse_field(src, "type", type_text,
                 "accepted: (signed|unsigned) char, (u)int8(_t), uchar, (unsigned) short (int), "
                 "(u)int16(_t), ushort, (unsigned) int, (u)int32(_t), uint, float, double");
  }
  h.type = *type;

  const std::string& sizes_text = required("sizes");
  const auto sizes = detail::split(sizes_text, ' ');
  {
    bool ok = sizes.size() == axes;
    for (std::size_t a = 0; ok && a < axes; ++a) {
      const auto v = detail::parse_int(sizes[a]);
      ok = v && *v >= 1 && *v <= kMaxVolumeSize && (a >= first || *v == 1);
      if (ok && a >= first) h.dims[static_cast<int>(a - first)] = static_cast<int>(*v);
    }
    if (!ok) {
      refuse_field(src, "sizes", sizes_text,
                   "give one size per axis (" + std::to_string(axes) + "), each from 1 to " +
                       std::to_string(kMaxVolumeSize) +
                       (axes == 4 ? ", the first 1 (one scalar per voxel)" : ""));
    }
  }

  const std::string& encoding_text = required("encoding");
  if (encoding_text == "raw") {
    h.encoding = NrrdEncoding::Raw;
  } else if (encoding_text == "gzip" || encoding_text == "gz") {
    h.encoding = NrrdEncoding::Gzip;
  } else {
    refuse_field(src, "encoding", encoding_text, "accepted: raw, gzip (or gz)");
  }

  if (const std::string* v = field("endian")) {
    if (*v == "little") {
      h.byte_order = ByteOrder::Little;
    } else if (*v == "big") {
      h.byte_order = ByteOrder::Big;
    } else {
      refuse_field(src, "endian", *v, "accepted: little, big");
    }
  } else if (scalar_size_bytes(h.type) > 1) {
    throw UserError(src + ": the NRRD header has no \"endian\" field, which type " +
                    quote_input(type_text) + " needs; add endian: little or endian: big");
  }

  if (const std::string* v = field("space dimension")) {
    if (detail::parse_int(*v) != 3) {
      refuse_field(src, "space dimension", *v, "deltacast reads volumes in 3D space: 3");
    }
  }

  if (const std::string* v = field("space directions")) {
    const auto tokens = split_vectors(*v);
    const std::string accepted =
        "deltacast reads axis-aligned volumes only: one (x,y,z) per axis, diagonal with positive "
        "entries from 1e-12 to 1e12, e.g. (0.5,0,0) (0,0.5,0) (0,0,2)" +
        std::string(axes == 4 ? ", after none for the first axis" : "");
    if (tokens.size() != axes || (axes == 4 && tokens.front() != "none")) {
      refuse_field(src, "space directions", *v, accepted);
    }
    for (std::size_t a = first; a < axes; ++a) {
      const auto d = parse_vector(tokens[a]);
      if (!d) refuse_field(src, "space directions", *v, accepted);
      const int k = static_cast<int>(a - first);
      const double along = (*d)[k];
      for (int b = 0; b < 3; ++b) {
        if (b != k && std::fabs((*d)[b]) > 1e-6 * std::fabs(along)) {
          throw UserError(src + ": NRRD field " + quote_input("space directions: " + *v) +
                          " is rotated (not diagonal); " + accepted +
                          " (resample the volume onto an axis-aligned grid first)");
        }
      }
      if (!is_spacing(along)) refuse_field(src, "space directions", *v, accepted);
      h.spacing[k] = static_cast<float>(along);
    }
  } else if (const std::string* s = field("spacings")) {
    const auto parts = detail::split(*s, ' ');
    bool ok = parts.size() == axes;
    for (std::size_t a = first; ok && a < axes; ++a) {
      const auto x = detail::parse_number(parts[a]);
      ok = x && is_spacing(*x);
      if (ok) h.spacing[static_cast<int>(a - first)] = static_cast<float>(*x);
    }
    if (!ok) {
      refuse_field(
          src, "spacings", *s,
          "give one spacing per axis, each from 1e-12 to 1e12" +
              std::string(axes == 4 ? " (the first, of the size-1 axis, may be nan)" : ""));
    }
  }

  if (const std::string* v = field("space origin")) {
    const auto o = parse_vector(detail::trimmed(*v));
    const bool fits = o && std::fabs(o->x) <= kMaxOriginMagnitude &&
                      std::fabs(o->y) <= kMaxOriginMagnitude &&
                      std::fabs(o->z) <= kMaxOriginMagnitude;
    if (!fits) {
      refuse_field(src, "space origin", *v, "give (x,y,z), three numbers from -1e12 to 1e12");
    }
    h.space_origin = glm::vec3(*o);
  }

  const auto number_field = [&](std::string_view name) -> std::optional<float> {
    const std::string* v = field(name);
    if (!v) return std::nullopt;
    const auto x = detail::parse_number(*v);
    if (!x || !std::isfinite(*x) || std::fabs(*x) > 1e38) {
      refuse_field(src, name, *v, "give a finite number");
    }
    return static_cast<float>(*x);
  };
  const auto min = number_field("min");
  const auto max = number_field("max");
  if (min && max && *min <= *max) h.value_range = ValueRange{*min, *max};

  if (const std::string* v = field("data file")) {
    const auto parts = detail::split(*v, ' ');
    const bool list = *v == "LIST" || v->rfind("LIST ", 0) == 0;
    const bool numbered = parts.size() >= 4 && v->find('%') != std::string::npos;
    if (v->empty() || list || numbered) {
      refuse_field(src, "data file", *v,
                   "give one data file (relative to the header's directory); lists of data "
                   "files are not read");
    }
    h.data_file = *v;
  }
  if (const std::string* v = field("line skip")) {
    const auto n = detail::parse_int(*v);
    if (!n || *n < 0) refuse_field(src, "line skip", *v, "give an integer of 0 or more");
    h.line_skip = *n;
  }
  if (const std::string* v = field("byte skip")) {
    const auto n = detail::parse_int(*v);
    if (!n || *n < -1 || *n > kMaxSkipBytes) {
      refuse_field(src, "byte skip", *v,
                   "give an integer from 0 to 2^50, or -1 (data at the end of a raw file)");
    }
    if (*n == -1 && h.encoding != NrrdEncoding::Raw) {
      refuse_field(src, "byte skip", *v, "-1 applies to the raw encoding only");
    }
    h.byte_skip = *n;
  }
  return h;
}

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
    return std::make_unique<NrrdVolumeSource>(h, std::move(raw));
  }

  if (file_bytes <= start) {
    throw UserError(data_path +
                    ": the NRRD header announces gzip data, but the file holds no "
                    "bytes after the header");
  }
  GzipLayout gzip{data_path, h.dims, h.type, order, start, h.byte_skip};
  {
    // Catches data that are not gzip at all when the volume is opened, not when a box is read.
    GzipStream stream(data_file, start, 1);
    std::array<std::byte, 1> first{};
    stream.read_at(0, first);
  }
  return std::make_unique<NrrdVolumeSource>(h, std::move(gzip));
}

}  // namespace deltacast
