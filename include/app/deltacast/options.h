// Everything a user can say on the command line, parsed and checked.
//
// parse_options() is a pure function of argv (it opens no file): every rank parses the same
// arguments and so reaches the same verdict, and a UserError needs no communication to be agreed
// on. open_inputs() then reads the files the options name, once; checks that need the rank count
// (--blocks against N, more ranks than voxels) are made by validate_for_ranks().
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "deltacast/camera.h"
#include "deltacast/camera_path.h"
#include "deltacast/enum_names.h"
#include "deltacast/exchange.h"
#include "deltacast/mesh.h"
#include "deltacast/network_model.h"
#include "deltacast/node_model.h"
#include "deltacast/raw_reader.h"
#include "deltacast/ray_caster.h"
#include "deltacast/regions.h"
#include "deltacast/swap_composite.h"
#include "deltacast/volume_source.h"

namespace deltacast {

enum class ExrPixelType { Half, Float };
inline constexpr EnumTable<ExrPixelType, 2> kExrPixelTypes{
    "EXR pixel type", {{{ExrPixelType::Half, "half"}, {ExrPixelType::Float, "float"}}}};
enum class ReportFormat { Json, Csv };
// Which clock prices the network phases of the emulated frame time.
enum class NetworkTime { Auto, Measured, Routed };
inline constexpr EnumTable<NetworkTime, 3> kNetworkTimes{"network time",
                                                         {{{NetworkTime::Auto, "auto"},
                                                           {NetworkTime::Measured, "measured"},
                                                           {NetworkTime::Routed, "routed"}}}};
// The on | off options (--octree, --adaptive, --shade, --sparse).
inline constexpr EnumTable<bool, 2> kOnOff{"switch", {{{true, "on"}, {false, "off"}}}};
// The paper's two classes of parallel algorithm (Sec. 4): object partition (each rank renders
// its block, pixels are redistributed and composited) or image partition (each rank renders whole
// rays for its screen tiles, bricks of the volume are redistributed; image_partition.h).
enum class Algorithm { Object, Image };
inline constexpr EnumTable<Algorithm, 2> kAlgorithms{
    "algorithm", {{{Algorithm::Object, "object"}, {Algorithm::Image, "image"}}}};

// Where the transfer function comes from: the built-in one, a preset (--tf NAME) or a file.
enum class TfSource { BuiltIn, Preset, File };

struct Options {
  // Data
  std::string volume = "gaussian:128";
  std::optional<RawSpec> raw;  // --dims/--type/--endian/--spacing/--header-skip, for FILE.raw
  std::string sources_path;    // empty: the built-in sources
  // From the volume's header, read by open_inputs():
  GridInfo grid = unit_cube_grid(glm::ivec3(128));
  glm::ivec3 dims{128};            // grid.dims
  std::string volume_description;  // one line: file, type, dims, spacing
  std::string volume_data_path;    // the file the samples are read from (a detached NRRD's data)
  // The volume opened (its header read) by open_inputs(); build_scene reads each rank's block
  // from it. Null before open_inputs().
  std::shared_ptr<const VolumeSource> volume_source;
  // The transfer function's control-point values mapped onto [lo, hi]; for file volumes without
  // --tf-range the built-in function or a preset is fitted to the data's range (a --tf file is
  // used as written).
  std::optional<glm::vec2> tf_range;
  bool iso_given = false;
  // Decomposition
  std::optional<glm::ivec3> blocks;
  // Camera: eye/look-at default to a view of the whole volume box when not given.
  CameraSpec camera;
  bool eye_given = false, look_at_given = false;
  int frames = 1;
  float orbit_deg = 0.0f;
  std::string camera_path_file;           // --camera-path: keys instead of eye/look-at/orbit
  std::optional<CameraPath> camera_path;  // read by open_inputs(), every frame's camera checked
  // Rendering
  RenderSettings render;
  std::string tf_path;  // --tf as given: a preset name or a file (read by open_inputs())
  TfSource tf_source = TfSource::BuiltIn;
  bool opacity_unit_given = false;  // else a --tf file's own unit is taken
  // Redistribution
  int region_px = 0;  // --region: a side in pixels; 0 = auto (region_side_px)
  Assignment assignment = Assignment::Random;
  std::uint64_t seed = 1;
  ExchangeMethod exchange = ExchangeMethod::PointToPoint;  // measured faster, docs/ARCHITECTURE.md
  WirePixelFormat wire_format = WirePixelFormat::Float32;
  CompositeChoice composite;  // --composite, direct by default
  bool sparse =
      false;  // --sparse: fragments, swap messages and the gather carry active pixels only
  bool redistribution_only = false;
  Algorithm algorithm = Algorithm::Object;  // --algorithm
  std::uint64_t cache_bytes = 0;            // --cache: fetched bricks kept across frames (image)
  // Virtual Delta
  std::string mesh_text = "auto";
  Topology topology = Topology::Mesh;
  MachineParams machine;
  NetworkTime network_time = NetworkTime::Auto;
  // What prices each rank's render and composite phases (--node): host thread CPU time, or the
  // phases' counts times a node's costs (node_model.h).
  NodeModel node;
  std::optional<std::string> node_file;  // --node FILE, read into `node` by open_inputs()
  // Hold each exchange (redistribution and gather) until the routed mesh model's time for the
  // bytes it moved has passed, so that wall time shows a Delta-like network.
  bool emulate_network = false;
  // Output
  std::string output = "out/frame.exr";
  bool no_output = false;
  std::string png;
  ExrPixelType exr_type = ExrPixelType::Half;
  std::string report_path;
  ReportFormat report_format = ReportFormat::Json;
  std::string dump_local_dir;  // --dump-local: every rank's local image of every frame
  bool overwrite = false;      // replace outputs that exist (else the run is refused)
  bool quiet = false;
  // One line each, printed once by rank 0 before the run (not with --quiet): options that
  // have no effect.
  std::vector<std::string> warnings;
};

struct ParseResult {
  Options options;
  bool exit_now = false;  // --help or --version: print `message` and exit 0
  std::string message;
};

// Throws UserError with one line for unknown options and bad values.
ParseResult parse_options(int argc, const char* const* argv);

// Reads what the options name, once, on every rank alike, after parse_options(): the --sources,
// the volume's header (grid, dims, volume_description, volume_data_path, volume_source), a --tf
// file, the --camera-path (every frame's camera checked) and a --node file; checks that the
// --dump-local folder can be made and that the start camera is valid for the volume. Throws
// UserError.
void open_inputs(Options& options);

// Checks that depend on the number of ranks (after open_inputs); throws UserError.
void validate_for_ranks(const Options& options, int ranks);

// The compositing regions' side for a run of `ranks` ranks: --region as given, or with auto
// auto_region_px of the image and the rank count.
int region_side_px(const Options& options, int ranks);

// Checks for a run on a simulated clock (SMPI, Communicator::clock_is_simulated): render threads
// and --emulate-network's holds would run on the host's real clock, which the simulation does not
// see; throws UserError.
void validate_for_simulated_clock(const Options& options);

// The output file of frame `frame` of `frames`: the --output path itself for one frame, its %d or
// %0Nd pattern filled in, or "name.NNNN.exr" when several frames share a plain path.
std::string frame_path(const std::string& pattern, int frame, int frames);

// The --dump-local file of rank `rank` for frame `frame`: DIR/frame.NNNN.rank.RRRR.exr.
std::string dump_local_path(const std::string& dir, int frame, int rank);

}  // namespace deltacast
