// The NRRD header: its fields read, checked and turned into an NrrdHeader.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <set>
#include <string_view>
#include <vector>

#include "deltacast/check.h"
#include "deltacast/nrrd.h"
#include "deltacast/quote.h"
#include "deltacast/text_fields.h"
#include "deltacast/volume_spec.h"

namespace deltacast {

namespace {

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

// The header's fields by canonical name, each given once and each known.
class HeaderFields {
 public:
  HeaderFields(const std::string& text, const std::string& source);

  const std::string& source() const { return source_; }
  const std::string* find(std::string_view name) const {
    const auto it = fields_.find(name);
    return it == fields_.end() ? nullptr : &it->second;
  }
  const std::string& required(std::string_view name) const {
    const std::string* v = find(name);
    if (!v) {
      throw UserError(source_ + ": the NRRD header has no \"" + std::string(name) +
                      "\" field; it needs dimension, type, sizes and encoding (and endian for "
                      "types wider than a byte)");
    }
    return *v;
  }
  [[noreturn]] void refuse(std::string_view name, std::string_view value,
                           const std::string& accepted) const {
    refuse_field(source_, name, value, accepted);
  }

 private:
  void check_known() const;

  std::string source_;
  std::map<std::string, std::string, std::less<>> fields_;
};

HeaderFields::HeaderFields(const std::string& text, const std::string& source) : source_(source) {
  const std::string& src = source_;
  auto lines = detail::split(text, '\n');
  for (auto& l : lines) {
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
  }
  const std::string_view magic = lines.empty() ? std::string_view() : lines.front();
  if (magic.size() != 8 || magic.substr(0, 7) != "NRRD000" || magic[7] < '1' || magic[7] > '5') {
    throw UserError(src + ": not a NRRD file (its first line is " + quote_input(magic, 40) +
                    ", not NRRD0001 .. NRRD0005)");
  }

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
    if (!fields_.emplace(name, value).second) {
      throw UserError(src + ": NRRD field " + quote_input(name) + " is given twice; give it once");
    }
  }
  check_known();
}

void HeaderFields::check_known() const {
  for (const auto& [name, value] : fields_) {
    static const std::set<std::string, std::less<>> kRead = {
        "dimension",        "type",         "sizes",           "endian", "encoding", "spacings",
        "space directions", "space origin", "space dimension", "min",    "max",      "data file",
        "line skip",        "byte skip"};
    if (!kRead.contains(name) && !kIgnoredFields.contains(name)) {
      throw UserError(source_ + ": unknown NRRD field " + quote_input(name) + "; " +
                      kAcceptedFields);
    }
  }
}

// The number of NRRD axes: 3, or 4 with a first axis of size 1.
std::size_t read_dimension(const HeaderFields& f) {
  const std::string& text = f.required("dimension");
  const auto dimension = detail::parse_int(text);
  if (!dimension || (*dimension != 3 && *dimension != 4)) {
    f.refuse("dimension", text,
             "deltacast reads scalar 3D volumes: dimension 3, or 4 with a first axis of size 1");
  }
  return static_cast<std::size_t>(*dimension);
}

void read_type(const HeaderFields& f, NrrdHeader& h) {
  const std::string& text = f.required("type");
  const auto type = nrrd_type(text);
  if (!type) {
    f.refuse("type", text,
             "accepted: (signed|unsigned) char, (u)int8(_t), uchar, (unsigned) short (int), "
             "(u)int16(_t), ushort, (unsigned) int, (u)int32(_t), uint, float, double");
  }
  h.type = *type;
}

void read_sizes(const HeaderFields& f, std::size_t axes, NrrdHeader& h) {
  const std::size_t first = axes - 3;  // index of the x axis among the NRRD axes
  const std::string& text = f.required("sizes");
  const auto sizes = detail::split(text, ' ');
  bool ok = sizes.size() == axes;
  for (std::size_t a = 0; ok && a < axes; ++a) {
    const auto v = detail::parse_int(sizes[a]);
    ok = v && *v >= 1 && *v <= kMaxVolumeSize && (a >= first || *v == 1);
    if (ok && a >= first) h.dims[static_cast<int>(a - first)] = static_cast<int>(*v);
  }
  if (!ok) {
    f.refuse("sizes", text,
             "give one size per axis (" + std::to_string(axes) + "), each from 1 to " +
                 std::to_string(kMaxVolumeSize) +
                 (axes == 4 ? ", the first 1 (one scalar per voxel)" : ""));
  }
}

void read_encoding_and_endian(const HeaderFields& f, NrrdHeader& h) {
  const std::string& encoding_text = f.required("encoding");
  if (encoding_text == "raw") {
    h.encoding = NrrdEncoding::Raw;
  } else if (encoding_text == "gzip" || encoding_text == "gz") {
    h.encoding = NrrdEncoding::Gzip;
  } else {
    f.refuse("encoding", encoding_text, "accepted: raw, gzip (or gz)");
  }

  if (const std::string* v = f.find("endian")) {
    if (*v == "little") {
      h.byte_order = ByteOrder::Little;
    } else if (*v == "big") {
      h.byte_order = ByteOrder::Big;
    } else {
      f.refuse("endian", *v, "accepted: little, big");
    }
  } else if (scalar_size_bytes(h.type) > 1) {
    throw UserError(f.source() + ": the NRRD header has no \"endian\" field, which type " +
                    quote_input(f.required("type")) + " needs; add endian: little or endian: big");
  }
}

// "space dimension", then the spacing from "space directions" (axis-aligned only), else from
// "spacings".
void read_space(const HeaderFields& f, std::size_t axes, NrrdHeader& h) {
  const std::size_t first = axes - 3;
  if (const std::string* v = f.find("space dimension")) {
    if (detail::parse_int(*v) != 3) {
      f.refuse("space dimension", *v, "deltacast reads volumes in 3D space: 3");
    }
  }
  if (const std::string* v = f.find("space directions")) {
    const auto tokens = split_vectors(*v);
    const std::string accepted =
        "deltacast reads axis-aligned volumes only: one (x,y,z) per axis, diagonal with positive "
        "entries from 1e-12 to 1e12, e.g. (0.5,0,0) (0,0.5,0) (0,0,2)" +
        std::string(axes == 4 ? ", after none for the first axis" : "");
    if (tokens.size() != axes || (axes == 4 && tokens.front() != "none")) {
      f.refuse("space directions", *v, accepted);
    }
    for (std::size_t a = first; a < axes; ++a) {
      const auto d = parse_vector(tokens[a]);
      if (!d) f.refuse("space directions", *v, accepted);
      const int k = static_cast<int>(a - first);
      const double along = (*d)[k];
      for (int b = 0; b < 3; ++b) {
        if (b != k && std::fabs((*d)[b]) > 1e-6 * std::fabs(along)) {
          throw UserError(f.source() + ": NRRD field " + quote_input("space directions: " + *v) +
                          " is rotated (not diagonal); " + accepted +
                          " (resample the volume onto an axis-aligned grid first)");
        }
      }
      if (!is_voxel_spacing(along)) f.refuse("space directions", *v, accepted);
      h.spacing[k] = static_cast<float>(along);
    }
  } else if (const std::string* s = f.find("spacings")) {
    const auto parts = detail::split(*s, ' ');
    bool ok = parts.size() == axes;
    for (std::size_t a = first; ok && a < axes; ++a) {
      const auto x = detail::parse_number(parts[a]);
      ok = x && is_voxel_spacing(*x);
      if (ok) h.spacing[static_cast<int>(a - first)] = static_cast<float>(*x);
    }
    if (!ok) {
      f.refuse("spacings", *s,
               "give one spacing per axis, each from 1e-12 to 1e12" +
                   std::string(axes == 4 ? " (the first, of the size-1 axis, may be nan)" : ""));
    }
  }
}

// "space origin", "min" and "max".
void read_origin_and_range(const HeaderFields& f, NrrdHeader& h) {
  if (const std::string* v = f.find("space origin")) {
    const auto o = parse_vector(detail::trimmed(*v));
    const bool fits = o && std::fabs(o->x) <= kMaxOriginMagnitude &&
                      std::fabs(o->y) <= kMaxOriginMagnitude &&
                      std::fabs(o->z) <= kMaxOriginMagnitude;
    if (!fits) f.refuse("space origin", *v, "give (x,y,z), three numbers from -1e12 to 1e12");
    h.space_origin = glm::vec3(*o);
  }
  const auto number_field = [&](std::string_view name) -> std::optional<float> {
    const std::string* v = f.find(name);
    if (!v) return std::nullopt;
    const auto x = detail::parse_number(*v);
    if (!x || !std::isfinite(*x) || std::fabs(*x) > 1e38)
      f.refuse(name, *v, "give a finite number");
    return static_cast<float>(*x);
  };
  const auto min = number_field("min");
  const auto max = number_field("max");
  if (min && max && *min <= *max) h.value_range = ValueRange{*min, *max};
}

// "data file", "line skip" and "byte skip": where the data are.
void read_data_location(const HeaderFields& f, NrrdHeader& h) {
  if (const std::string* v = f.find("data file")) {
    const auto parts = detail::split(*v, ' ');
    const bool list = *v == "LIST" || v->rfind("LIST ", 0) == 0;
    const bool numbered = parts.size() >= 4 && v->find('%') != std::string::npos;
    if (v->empty() || list || numbered) {
      f.refuse("data file", *v,
               "give one data file (relative to the header's directory); lists of data "
               "files are not read");
    }
    h.data_file = *v;
  }
  if (const std::string* v = f.find("line skip")) {
    const auto n = detail::parse_int(*v);
    if (!n || *n < 0) f.refuse("line skip", *v, "give an integer of 0 or more");
    h.line_skip = *n;
  }
  if (const std::string* v = f.find("byte skip")) {
    const auto n = detail::parse_int(*v);
    if (!n || *n < -1 || *n > kMaxSkipBytes) {
      f.refuse("byte skip", *v,
               "give an integer from 0 to 2^50, or -1 (data at the end of a raw file)");
    }
    if (*n == -1 && h.encoding != NrrdEncoding::Raw) {
      f.refuse("byte skip", *v, "-1 applies to the raw encoding only");
    }
    h.byte_skip = *n;
  }
}

}  // namespace

GridInfo NrrdHeader::grid() const {
  const glm::vec3 origin = space_origin ? *space_origin - 0.5f * spacing : glm::vec3(0.0f);
  return {dims, origin, spacing};
}

NrrdHeader parse_nrrd_header(const std::string& text, const std::string& source_name) {
  const HeaderFields fields(text, source_name);
  NrrdHeader h;
  const std::size_t axes = read_dimension(fields);
  read_type(fields, h);
  read_sizes(fields, axes, h);
  read_encoding_and_endian(fields, h);
  read_space(fields, axes, h);
  read_origin_and_range(fields, h);
  read_data_location(fields, h);
  return h;
}

}  // namespace deltacast
