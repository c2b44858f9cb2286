// The compute side of the virtual Delta: what a node's render and composite phases cost, priced
// from counts of the work done (rays, samples, shadings, pixels...), which do not depend on the
// machine that ran them, times a cost per operation of the node being emulated.
//
// Pure (no MPI, no clocks): the frame loop collects the counts and charges them; a test can
// charge any counts. The network side of the same machine is network_model.h.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace deltacast {

// Counts of one rank's render phase (RenderStats and the pixels it then packs for the wire).
struct RenderCounts {
  std::uint64_t rays_cast = 0;        // rays traced (each set up and clipped to the block)
  std::uint64_t samples = 0;          // samples taken (trilinear reads and their classification)
  std::uint64_t shadings = 0;         // shadings (iso crossings blended, shaded dvr samples lit)
  std::uint64_t interpolated_px = 0;  // pixels filled by adaptive sampling's interpolation
  std::uint64_t packed_px = 0;        // local-image pixels packed for other ranks' regions
};

// Counts of one rank's composite phase.
struct CompositeCounts {
  std::uint64_t unpacked_px = 0;  // pixels of the fragments received from other ranks
  std::uint64_t over_px = 0;      // over() calls, one per pixel of every fragment
  std::uint64_t packed_px = 0;    // pixels of the composited regions packed for the gather
};

// Seconds one node spends per operation. Every field is >= 0 and finite.
struct NodeCosts {
  double frame_s = 0.0;         // per render phase: what a frame costs a node whatever it draws
  double ray_s = 0.0;           // per ray traced: camera ray, box and depth clipping, run search
  double sample_s = 0.0;        // per sample: position, cell, 8-voxel trilinear read, classify
  double shading_s = 0.0;       // per shading: (iso: crossing refinement,) gradient, Blinn-Phong
  double interpolated_s = 0.0;  // per interpolated pixel: barycentric weights, 4 channels
  double over_s = 0.0;          // per composited pixel: one over() of premultiplied RGBA
  double pack_s = 0.0;          // per pixel packed into a message (either phase)
  double unpack_s = 0.0;        // per pixel unpacked from a message
};

// Seconds of a render phase (frame_s plus each count times its cost) and of a composite phase.
double charge_render(const NodeCosts& costs, const RenderCounts& counts);
double charge_composite(const NodeCosts& costs, const CompositeCounts& counts);

// The i860 preset: a 40 MHz i860 XR node of the Touchstone Delta (node_model.cpp says where each
// figure comes from: cycle estimates per operation, one fitted scale over all of them and the
// fitted frame_s, from scripts/calibrate_node.py).
NodeCosts i860_costs();

// What prices a rank's compute: the host's own thread CPU time (`host`, measured, differs between
// machines and runs) or a NodeCosts (i860 or a file, deterministic).
struct NodeModel {
  std::string name = "host";  // "host", "i860" or the file's path, as the report shows it
  bool measured = true;       // host: thread CPU time; else `costs`
  NodeCosts costs;
};

// The named models: "host" and "i860"; nullopt for any other name.
std::optional<NodeModel> preset_node_model(std::string_view name);
// A costs file's text (--node FILE, read by the app): a JSON object giving every NodeCosts field
// by name, in seconds, e.g. {"ray_s": 1e-5, "sample_s": 2e-6, ...}, and nothing else. Throws
// UserError with one line naming `source_name` for bad JSON, a missing or unknown key, or a value
// that is not a finite number >= 0.
NodeCosts parse_node_costs(const std::string& json_text, const std::string& source_name);

}  // namespace deltacast
