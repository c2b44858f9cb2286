#include "deltacast/raw_reader.h"

#include <cmath>
#include <sstream>
#include <utility>

#include "box_runs.h"
#include "deltacast/check.h"
#include "deltacast/text_fields.h"
#include "deltacast/volume_spec.h"
#include "posix_file.h"

namespace deltacast {

namespace detail {

void refuse_non_finite(const std::string& path, const glm::ivec3& voxel, float value) {
  std::ostringstream s;
  s << path << ": voxel (" << voxel.x << "," << voxel.y << "," << voxel.z << ") is "
    << (std::isnan(value) ? "NaN" : "infinite (or beyond float range)")
    << "; deltacast reads finite values only (NaN and infinite values are refused, not replaced)";
  throw UserError(s.str());
}

}  // namespace detail

namespace {

std::string dims_text(const glm::ivec3& d) {
  return std::to_string(d.x) + "," + std::to_string(d.y) + "," + std::to_string(d.z);
}

}  // namespace

glm::ivec3 parse_raw_dims(const std::string& text) {
  const auto parts = detail::split(text, ',');
  glm::ivec3 dims(0);
  bool ok = parts.size() == 3;
  for (std::size_t a = 0; ok && a < 3; ++a) {
    const auto v = detail::parse_int(parts[a]);
    ok = v && *v >= 1 && *v <= kMaxVolumeSize;
    if (ok) dims[static_cast<int>(a)] = static_cast<int>(*v);
  }
  if (!ok) {
    throw UserError("--dims " + text + ": give X,Y,Z, three integers from 1 to " +
                    std::to_string(kMaxVolumeSize));
  }
  return dims;
}

ScalarType parse_raw_type(const std::string& text) {
  return parse_enum(kScalarTypes, text, "--type");
}

ByteOrder parse_raw_endian(const std::string& text) {
  return parse_enum(kByteOrders, text, "--endian");
}

glm::vec3 parse_raw_spacing(const std::string& text) {
  const auto parts = detail::split(text, ',');
  glm::vec3 spacing(0.0f);
  bool ok = parts.size() == 3 || parts.size() == 1;
  for (std::size_t a = 0; ok && a < parts.size(); ++a) {
    const auto v = detail::parse_number(parts[a]);
    ok = v && is_voxel_spacing(*v);
    if (ok) spacing[static_cast<int>(a)] = static_cast<float>(*v);
  }
  if (!ok) {
    throw UserError("--spacing " + text +
                    ": give SX,SY,SZ or one S for every axis, each from 1e-12 to 1e12");
  }
  return parts.size() == 1 ? glm::vec3(spacing.x) : spacing;
}

std::int64_t parse_raw_header_skip(const std::string& text) {
  const auto v = detail::parse_int(text);
  if (!v || *v < 0 || *v > kMaxSkipBytes) {
    throw UserError("--header-skip " + text +
                    ": give the number of bytes before the samples, "
                    "an integer from 0 to 2^50");
  }
  return *v;
}

std::int64_t RawLayout::data_bytes() const {
  return std::int64_t{dims.x} * dims.y * dims.z *
         static_cast<std::int64_t>(scalar_size_bytes(type));
}

std::vector<float> read_raw_box(const RawLayout& layout, const Box3i& box) {
  const detail::PosixFile file(layout.path);
  return detail::read_box_runs(layout.dims, layout.type, layout.byte_order, box, layout.path,
                               [&](std::int64_t offset, std::span<std::byte> dst) {
                                 file.read_exact_at(layout.data_offset_bytes + offset, dst);
                               });
}

namespace {

class RawVolumeSource final : public VolumeSource {
 public:
  RawVolumeSource(RawLayout layout, const glm::vec3& spacing)
      : layout_(std::move(layout)), spacing_(spacing) {}

  GridInfo grid() const override { return {layout_.dims, glm::vec3(0.0f), spacing_}; }
  VolumeDescription description() const override {
    VolumeDescription d;
    d.kind = VolumeKind::Raw;
    d.path = layout_.path;
    d.type = layout_.type;
    d.byte_order = layout_.byte_order;
    return d;
  }
  std::vector<float> read_box(const Box3i& box) const override {
    return read_raw_box(layout_, box);
  }

 private:
  RawLayout layout_;
  glm::vec3 spacing_;
};

}  // namespace

std::unique_ptr<VolumeSource> open_raw_volume(const std::string& path, const RawSpec& spec) {
  if (glm::any(glm::lessThan(spec.dims, glm::ivec3(1))) ||
      glm::any(glm::greaterThan(spec.dims, glm::ivec3(kMaxVolumeSize)))) {
    throw UserError("--volume " + path + " is a raw file: give its size with --dims X,Y,Z (" +
                    (spec.dims == glm::ivec3(0) ? std::string("none was given")
                                                : "not " + dims_text(spec.dims)) +
                    "), each from 1 to " + std::to_string(kMaxVolumeSize));
  }
  if (!spec.type) {
    throw UserError("--volume " + path + " is a raw file: give its sample type with --type " +
                    enum_choices(kScalarTypes));
  }
  if (!glm::all(glm::greaterThan(spec.spacing, glm::vec3(0.0f))) ||
      !std::isfinite(spec.spacing.x) || !std::isfinite(spec.spacing.y) ||
      !std::isfinite(spec.spacing.z)) {
    throw UserError("--spacing for " + path + ": give finite positive numbers SX,SY,SZ");
  }
  if (spec.header_skip_bytes < 0 || spec.header_skip_bytes > kMaxSkipBytes) {
    throw UserError("--header-skip for " + path + ": give an integer from 0 to 2^50");
  }
  RawLayout layout{path, spec.dims, *spec.type, spec.byte_order, spec.header_skip_bytes};
  const detail::PosixFile file(path);
  const std::int64_t need = layout.data_offset_bytes + layout.data_bytes();
  const std::int64_t have = file.size_bytes();
  if (have != need) {
    std::ostringstream s;
    s << path << ": the file holds " << have << " bytes, but --dims " << dims_text(spec.dims)
      << " --type " << scalar_type_name(*spec.type) << " --header-skip " << spec.header_skip_bytes
      << " describe exactly " << need << " (header skip + " << spec.dims.x << "*" << spec.dims.y
      << "*" << spec.dims.z << " samples of " << scalar_size_bytes(*spec.type) << " bytes)";
    throw UserError(s.str());
  }
  return std::make_unique<RawVolumeSource>(std::move(layout), spec.spacing);
}

}  // namespace deltacast
