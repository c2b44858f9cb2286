// Where a rank's voxels come from: the analytic Gaussian field or a file, read one box at a time.
//
// A VolumeSource knows the volume's lattice (grid(): dims, and world space as in grid.h, voxel i's
// centre at origin + (i + 0.5) * spacing) and produces the values of any sub-box of it as float,
// x fastest, then y, then z. read_box reads only what that box needs: a file-backed source uses
// positioned reads of the box's x-runs, so memory grows with the box, not the volume (the gzip
// NRRD source is the exception in time, not memory: see nrrd.h).
//
// Nothing here is collective: each rank opens its own source and reads its own box. Opening checks
// everything that can be checked without reading the samples (the header, the file's size);
// read_box can still throw UserError for what only the samples show (a non-finite value, a gzip
// stream that ends early), and then only on the ranks whose boxes reach it, so a caller must treat
// a UserError from read_box like any other rank-local failure (the app aborts every rank).
//
// Non-finite samples (NaN, +-Inf) are refused: read_box throws UserError naming the file and the
// voxel. Renderers have no meaningful colour for them, and replacing them silently would hide a
// broken file.
#pragma once

#include <algorithm>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "deltacast/gaussian_field.h"
#include "deltacast/grid.h"
#include "deltacast/scalar_type.h"
#include "deltacast/value_range.h"
#include "deltacast/volume_spec.h"

namespace deltacast {

// The range of `values` (empty for no values).
ValueRange value_range(std::span<const float> values);

enum class VolumeKind { Gaussian, Raw, Nrrd };

struct VolumeDescription {
  VolumeKind kind = VolumeKind::Gaussian;
  // The data file read (for a detached NRRD, the data file, not the header); for the Gaussian
  // field the sources file, empty for the built-in sources.
  std::string path;
  // The stored sample type (float32 for the Gaussian field, which is computed in float).
  ScalarType type = ScalarType::Float32;
  ByteOrder byte_order = ByteOrder::Little;
  bool gzip = false;
  // Known without reading the samples only when the file says so (NRRD "min:" and "max:").
  std::optional<ValueRange> value_range;
};

// One line for logs and reports, e.g. "ct.raw: 512x512x300 int16 big-endian, spacing 0.5,0.5,1".
std::string describe(const VolumeDescription& description, const GridInfo& grid);

class VolumeSource {
 public:
  virtual ~VolumeSource() = default;

  virtual GridInfo grid() const = 0;
  virtual VolumeDescription description() const = 0;
  // Values at the voxels of `box`, x fastest. `box` must be non-empty and lie inside
  // grid().dims (a broken invariant otherwise, InternalError). Throws UserError for bad samples.
  virtual std::vector<float> read_box(const Box3i& box) const = 0;
};

// The analytic field sampled at the voxel centres of spec.dims over the unit cube.
std::unique_ptr<VolumeSource> make_gaussian_volume(const GaussianSpec& spec, GaussianField field,
                                                   std::string sources_path = {});

struct RawSpec;

// The --volume option's source:
//   "gaussian", "gaussian:SIZE", "gaussian:XxYxZ"  the analytic field, sources from
//                                                  `sources_path` (empty: the built-in set);
//   FILE.nrrd, FILE.nhdr                           a NRRD file (attached or detached header);
//   FILE.raw                                       a raw file laid out as *raw_options says.
// Extensions are matched case-insensitively. raw_options_or_null must be non-null exactly for a
// raw file, and sources_path empty for a file: a caller passes what the user gave, and options
// that would be ignored are refused. Throws UserError, one line naming the value and what is
// accepted.
std::unique_ptr<VolumeSource> open_volume(const std::string& volume_option,
                                          const RawSpec* raw_options_or_null,
                                          const std::string& sources_path);

}  // namespace deltacast
