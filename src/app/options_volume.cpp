// What of the options concerns the files they name: open_inputs() reads the sources, the volume's
// header, a --tf file, the --camera-path and a --node file, once, after parsing; then the checks
// against the rank count.
#include <sys/stat.h>
#include <unistd.h>

#include <sstream>

#include "deltacast/block_decomposition.h"
#include "deltacast/camera.h"
#include "deltacast/gaussian_field.h"
#include "deltacast/input_file.h"
#include "deltacast/options.h"
#include "deltacast/quote.h"
#include "deltacast/scene.h"
#include "deltacast/tf_presets.h"
#include "deltacast/volume_source.h"
#include "deltacast/volume_spec.h"
#include "options_internal.h"
#include "text_parse.h"

namespace deltacast {

namespace {

using detail::naming_option;
using detail::str;

// --node: a named model, or a JSON file of costs (node_model.h).
NodeModel read_node_file(const std::string& text) {
  const std::string accepted = "give host, i860 or a JSON file of seconds per operation";
  std::string why;
  const int fd = open_regular_file(text, &why);
  if (fd < 0) {
    throw UserError("--node " + quote_input(text) + " is not host, i860 or a readable file (" +
                    why + "); " + accepted);
  }
  ::close(fd);
  NodeModel m;
  m.name = text;
  m.measured = false;
  m.costs = parse_node_costs(read_regular_file(text, "--node"), text);
  return m;
}

// --sources and --volume: the volume opened, its header read (and the file's size checked),
// which every rank can afford; build_scene reads each rank's block from it.
void open_volume_of(Options& o) {
  if (!o.sources_path.empty() && names_gaussian_volume(o.volume)) {
    (void)naming_option("--sources", [&] { return load_gaussian_sources(o.sources_path); });
  }
  std::shared_ptr<const VolumeSource> source =
      open_volume(o.volume, o.raw ? &*o.raw : nullptr, o.sources_path);
  o.grid = source->grid();
  o.dims = o.grid.dims;
  o.volume_description = describe(source->description(), o.grid);
  o.volume_data_path = source->description().path;
  o.volume_source = std::move(source);
}

// --tf FILE: read, and its opacity unit taken unless --opacity-unit is given.
void read_tf_file(Options& o) {
  struct stat st {};
  if (::stat(o.tf_path.c_str(), &st) != 0) {
    throw UserError("--tf " + o.tf_path + " is neither a preset nor a file: give one of " +
                    tf_preset_names() + " or a transfer function file");
  }
  if (!S_ISREG(st.st_mode)) {
    throw UserError("--tf " + o.tf_path + " is " + file_kind_name(st.st_mode) +
                    ", not a regular file: give one of " + tf_preset_names() +
                    " or a transfer function file");
  }
  o.render.tf = naming_option("--tf", [&] { return load_transfer_function(o.tf_path); });
  if (!o.opacity_unit_given && o.render.tf.unit_distance) {
    o.render.opacity_unit = *o.render.tf.unit_distance;
  }
}

// --camera-path: the keys read and every frame's camera checked.
void read_camera_path(Options& o) {
  o.camera_path =
      naming_option("--camera-path", [&] { return load_camera_path(o.camera_path_file); });
  for (int f = 0; f < o.frames; ++f) {
    const CameraSpec c = camera_path_frame(*o.camera_path, f, o.frames, o.camera);
    try {
      (void)Camera(c);
    } catch (const UserError& e) {
      throw UserError("--camera-path " + o.camera_path_file + ": frame " + std::to_string(f) +
                      " has no valid camera (eye " + str(c.eye) + ", look-at " + str(c.look_at) +
                      ", up " + str(c.up) + "): " + e.what());
    }
  }
}

// The start camera with its defaults for this volume: checked here, on every rank alike, so that
// no rank meets a bad one first in the middle of a frame, where it could only abort the job.
void check_start_camera(const Options& o) {
  const CameraSpec camera = resolve_camera(o, o.grid);
  try {
    (void)Camera(camera);
  } catch (const UserError& e) {
    throw UserError(std::string(e.what()) + " (eye " + str(camera.eye) + ", look-at " +
                    str(camera.look_at) + ", up " + str(camera.up) + ")");
  }
}

}  // namespace

void open_inputs(Options& o) {
  open_volume_of(o);
  if (o.tf_source == TfSource::File) read_tf_file(o);
  if (!o.camera_path_file.empty()) read_camera_path(o);
  if (!o.dump_local_dir.empty()) detail::check_dump_folder(o.dump_local_dir);
  check_start_camera(o);
  if (o.node_file) o.node = read_node_file(*o.node_file);
}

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
