#include "deltacast/volume_source.h"

#include <algorithm>
#include <cctype>
#include <sstream>
#include <utility>

#include "deltacast/check.h"
#include "deltacast/nrrd.h"
#include "deltacast/raw_reader.h"
#include "posix_file.h"

namespace deltacast {

ValueRange value_range(std::span<const float> values) {
  ValueRange r;
  for (const float v : values) r.include(v);
  return r;
}

std::string describe(const VolumeDescription& d, const GridInfo& grid) {
  std::ostringstream s;
  switch (d.kind) {
    case VolumeKind::Gaussian:
      s << "gaussian (" << (d.path.empty() ? std::string("built-in sources") : d.path) << ")";
      break;
    case VolumeKind::Raw:
    case VolumeKind::Nrrd:
      s << d.path;
      break;
  }
  s << ": " << grid.dims.x << "x" << grid.dims.y << "x" << grid.dims.z << " "
    << scalar_type_name(d.type);
  if (d.kind != VolumeKind::Gaussian && scalar_size_bytes(d.type) > 1) {
    s << " " << byte_order_name(d.byte_order) << "-endian";
  }
  if (d.gzip) s << " gzip";
  s << ", spacing " << grid.spacing.x << "," << grid.spacing.y << "," << grid.spacing.z
    << ", origin " << grid.origin.x << "," << grid.origin.y << "," << grid.origin.z;
  if (d.value_range) s << ", values " << d.value_range->min << ".." << d.value_range->max;
  return s.str();
}

namespace {

class GaussianVolumeSource final : public VolumeSource {
 public:
  GaussianVolumeSource(const GaussianSpec& spec, GaussianField field, std::string sources_path)
      : grid_(unit_cube_grid(spec.dims)),
        field_(std::move(field)),
        sources_path_(std::move(sources_path)) {}

  GridInfo grid() const override { return grid_; }
  VolumeDescription description() const override {
    VolumeDescription d;
    d.kind = VolumeKind::Gaussian;
    d.path = sources_path_;
    return d;
  }
  std::vector<float> read_box(const Box3i& box) const override {
    DELTACAST_CHECK(!box.empty());
    DELTACAST_CHECK(glm::all(glm::greaterThanEqual(box.lo, glm::ivec3(0))));
    DELTACAST_CHECK(glm::all(glm::lessThanEqual(box.hi, grid_.dims)));
    return sample_field(field_, grid_, box);
  }

 private:
  GridInfo grid_;
  GaussianField field_;
  std::string sources_path_;
};

std::string lower_extension(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  const std::size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return {};
  std::string ext = path.substr(dot);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

constexpr const char* kRawOptions = "--dims, --type, --endian, --spacing and --header-skip";

}  // namespace

std::unique_ptr<VolumeSource> make_gaussian_volume(const GaussianSpec& spec, GaussianField field,
                                                   std::string sources_path) {
  return std::make_unique<GaussianVolumeSource>(spec, std::move(field), std::move(sources_path));
}

std::unique_ptr<VolumeSource> open_volume(const std::string& volume_option,
                                          const RawSpec* raw_options_or_null,
                                          const std::string& sources_path) {
  const std::string ext = lower_extension(volume_option);
  const bool is_file = ext == ".nrrd" || ext == ".nhdr" || ext == ".raw";
  if (!is_file && volume_option.rfind("gaussian", 0) == 0) {
    const GaussianSpec spec = parse_gaussian_spec(volume_option);
    if (raw_options_or_null) {
      throw UserError(std::string(kRawOptions) + " describe raw files; --volume " + volume_option +
                      " is the analytic field and takes none of them");
    }
    GaussianField field =
        sources_path.empty() ? default_gaussian_field() : load_gaussian_sources(sources_path);
    return make_gaussian_volume(spec, std::move(field), sources_path);
  }
  if (!is_file) {
    throw UserError("--volume " + volume_option +
                    ": give gaussian, gaussian:SIZE or gaussian:XxYxZ, a NRRD file (.nrrd or "
                    ".nhdr) or a raw file (.raw, with --dims and --type)");
  }
  if (!sources_path.empty()) {
    throw UserError("--sources " + sources_path +
                    " applies to the gaussian volume only, not to "
                    "--volume " +
                    volume_option);
  }
  if (ext == ".raw") {
    if (!raw_options_or_null) {
      // A file that cannot be read says so before its layout is asked for.
      (void)detail::PosixFile(volume_option);
      throw UserError("--volume " + volume_option +
                      " is a raw file: give its layout with --dims X,Y,Z and --type T (and "
                      "--endian, --spacing, --header-skip where needed)");
    }
    return open_raw_volume(volume_option, *raw_options_or_null);
  }
  if (raw_options_or_null) {
    throw UserError(std::string(kRawOptions) + " describe raw files; --volume " + volume_option +
                    " is a NRRD file whose header gives its layout");
  }
  return open_nrrd_volume(volume_option);
}

}  // namespace deltacast
