// What of the options concerns the volume: the raw file's layout and the sources are read and the
// header opened once while parsing; the checks against the rank count come later.
#include <sstream>

#include "deltacast/block_decomposition.h"
#include "deltacast/gaussian_field.h"
#include "deltacast/options.h"
#include "deltacast/volume_source.h"
#include "deltacast/volume_spec.h"
#include "options_internal.h"
#include "text_parse.h"

namespace deltacast {

namespace detail {

void resolve_volume(const OptionTexts& t, Options& o) {
  const bool raw_given = !t.raw_dims.empty() || !t.raw_type.empty() || !t.raw_endian.empty() ||
                         !t.raw_spacing.empty() || !t.raw_skip.empty();
  if (raw_given) {
    RawSpec raw;
    if (!t.raw_dims.empty()) raw.dims = parse_raw_dims(t.raw_dims);
    if (!t.raw_type.empty()) raw.type = parse_raw_type(t.raw_type);
    if (!t.raw_endian.empty()) raw.byte_order = parse_raw_endian(t.raw_endian);
    if (!t.raw_spacing.empty()) raw.spacing = parse_raw_spacing(t.raw_spacing);
    if (!t.raw_skip.empty()) raw.header_skip_bytes = parse_raw_header_skip(t.raw_skip);
    o.raw = raw;
  }
  if (!o.sources_path.empty() && names_gaussian_volume(o.volume)) {
    (void)naming_option("--sources", [&] { return load_gaussian_sources(o.sources_path); });
  }
  {
    // Opening reads only the header (and checks the file's size), so every rank can afford it.
    const auto source = open_volume(o.volume, o.raw ? &*o.raw : nullptr, o.sources_path);
    o.grid = source->grid();
    o.dims = o.grid.dims;
    o.volume_description = describe(source->description(), o.grid);
    o.volume_data_path = source->description().path;
  }
}

}  // namespace detail

using detail::counted;

int region_side_px(const Options& o, int ranks) {
  return o.region_px > 0 ? o.region_px
                         : auto_region_px(o.camera.width_px, o.camera.height_px, ranks);
}

void validate_for_simulated_clock(const Options& o) {
  if (o.render.threads > 1) {
    throw UserError("--threads " + std::to_string(o.render.threads) +
                    ": under SMPI each simulated node renders on one thread; give --threads 1");
  }
  if (o.emulate_network) {
    throw UserError(
        "--emulate-network holds exchanges on the host's clock; under SMPI the network is "
        "simulated already: leave it out");
  }
}

void validate_for_ranks(const Options& o, int ranks) {
  check_composite_choice(o.composite, ranks);
  if (o.blocks) {
    const glm::ivec3 b = *o.blocks;
    std::ostringstream s;
    s << "--blocks " << b.x << "," << b.y << "," << b.z;
    const std::string accepted =
        ": give three positive counts whose product is " + std::to_string(ranks);
    if (b.x < 1 || b.y < 1 || b.z < 1) {
      throw UserError(s.str() + " has a count below 1" + accepted);
    }
    // Each count is at most the ranks in a valid split, so checking them first keeps the product
    // from overflowing.
    const bool too_many = b.x > ranks || b.y > ranks || b.z > ranks;
    const long long product = too_many ? 0 : static_cast<long long>(b.x) * b.y * b.z;
    if (too_many || product != ranks) {
      s << " makes " << (too_many ? "more than " : "")
        << counted(too_many ? ranks : product, "block") << " but there "
        << (ranks == 1 ? "is " : "are ") << counted(ranks, "rank") << accepted;
      throw UserError(s.str());
    }
  }
  const std::int64_t voxels = std::int64_t{o.dims.x} * o.dims.y * o.dims.z;
  if (ranks > voxels) {
    std::ostringstream s;
    s << counted(ranks, "rank") << " are more than the " << counted(voxels, "voxel")
      << " of --volume " << o.volume << ": run at most one rank per voxel";
    throw UserError(s.str());
  }
  if (o.blocks) {
    (void)make_block_grid(o.dims, *o.blocks);
  } else {
    const glm::ivec3 b = default_block_counts(o.dims, ranks);
    try {
      (void)make_block_grid(o.dims, b);
    } catch (const UserError&) {
      std::ostringstream s;
      s << counted(ranks, "rank") << " split --volume " << o.volume << " into " << b.x << "," << b.y
        << "," << b.z << " blocks, more than its voxels along an axis: give --blocks with at most "
        << o.dims.x << "," << o.dims.y << "," << o.dims.z << " blocks along x,y,z";
      throw UserError(s.str());
    }
  }
  (void)parse_mesh_shape(o.mesh_text, ranks, o.topology);
}

}  // namespace deltacast
