#include "deltacast/node_model.h"

#include <cmath>

#include <nlohmann/json.hpp>

#include "deltacast/check.h"
#include "deltacast/quote.h"

namespace deltacast {

double charge_render(const NodeCosts& c, const RenderCounts& n) {
  return c.frame_s + static_cast<double>(n.rays_cast) * c.ray_s +
         static_cast<double>(n.samples) * c.sample_s +
         static_cast<double>(n.shadings) * c.shading_s +
         static_cast<double>(n.interpolated_px) * c.interpolated_s +
         static_cast<double>(n.packed_px) * c.pack_s;
}

double charge_composite(const NodeCosts& c, const CompositeCounts& n) {
  return static_cast<double>(n.unpacked_px) * c.unpack_s +
         static_cast<double>(n.over_px) * c.over_s + static_cast<double>(n.packed_px) * c.pack_s;
}

namespace {

// The i860 XR at 40 MHz: one cycle is 25 ns. Cycles per operation are estimates for compiled C on
// that processor (no divide instruction: a reciprocal approximation and Newton steps, ~20 cycles;
// square root likewise, ~30; an 8 KB data cache that a block's voxels do not fit, so a trilinear
// read's eight loads mostly miss, ~10 cycles each; floating point pipelined but rarely dual-issued
// by the compilers of the time).
constexpr double kI860CycleS = 1.0 / 40e6;
// Ray set-up: the camera ray (normalize: a square root and a reciprocal), six slab divides
// against the block's box, the depth-range clip and the owned-run search: ~500 cycles.
constexpr double kRayCycles = 500.0;
// A sample: position (3 multiply-adds), cell (3 float-to-int conversions), address, 8 loads,
// 7 lerps (14 flops), the octree flag and the isovalue compare: ~120 cycles.
constexpr double kSampleCycles = 120.0;
// A shading: one more trilinear read and regula falsi, a central-difference gradient (six more
// reads), normalization, and Phong (the specular power through log and exp): ~1200 cycles. A
// shaded dvr sample (no refinement; its gradient from the cell corners' differences, 32 reads) is
// charged the same.
constexpr double kShadingCycles = 1200.0;
// An interpolated pixel: three integer cross products and 12 multiply-adds: ~40 cycles.
constexpr double kInterpolatedCycles = 40.0;
// An over: 8 loads, 1 subtract, 4 multiply-adds, 4 stores: ~24 cycles.
constexpr double kOverCycles = 24.0;
// Packing or unpacking a pixel: 16 bytes copied or converted: ~12 cycles.
constexpr double kPackCycles = 12.0;

// Fitted by scripts/calibrate_node.py to the paper's Fig. 16 on the cells of the underlined
// 32^3-per-node diagonal (64^3 on 8, 128^3 on 64, 192^3 on 216 nodes; results/node_calibration.md):
// one scale over every cycle estimate above (their ratios stay as reasoned) and a fixed time per
// frame and node for what the counts do not see (view set-up, clearing buffers, synchronisation).
constexpr double kCycleScale = 1.766;
constexpr double kFrameS = 0.08443;

const char* const kKeys[] = {"frame_s",        "ray_s",  "sample_s", "shading_s",
                             "interpolated_s", "over_s", "pack_s",   "unpack_s"};

double* field(NodeCosts& c, std::string_view key) {
  if (key == "frame_s") return &c.frame_s;
  if (key == "ray_s") return &c.ray_s;
  if (key == "sample_s") return &c.sample_s;
  if (key == "shading_s") return &c.shading_s;
  if (key == "interpolated_s") return &c.interpolated_s;
  if (key == "over_s") return &c.over_s;
  if (key == "pack_s") return &c.pack_s;
  if (key == "unpack_s") return &c.unpack_s;
  return nullptr;
}

std::string key_list() {
  std::string s;
  for (const char* k : kKeys) s += std::string(s.empty() ? "" : ", ") + k;
  return s;
}

}  // namespace

NodeCosts i860_costs() {
  NodeCosts c;
  const double cycle_s = kCycleScale * kI860CycleS;
  c.frame_s = kFrameS;
  c.ray_s = kRayCycles * cycle_s;
  c.sample_s = kSampleCycles * cycle_s;
  c.shading_s = kShadingCycles * cycle_s;
  c.interpolated_s = kInterpolatedCycles * cycle_s;
  c.over_s = kOverCycles * cycle_s;
  c.pack_s = kPackCycles * cycle_s;
  c.unpack_s = kPackCycles * cycle_s;
  return c;
}

NodeCosts parse_node_costs(const std::string& json_text, const std::string& source_name) {
  const std::string what = "--node " + source_name + ": ";
  const std::string form = "give a JSON object of seconds with the keys " + key_list();
  constexpr std::size_t kMaxBytes = 64 * 1024;
  if (json_text.size() > kMaxBytes) {
    throw UserError(what + "holds " + std::to_string(json_text.size()) +
                    " bytes; a costs file is a few lines (at most 65536 bytes): " + form);
  }
  // A costs file is one flat object: anything nested is refused as soon as the parser meets it.
  const auto flat = [&](int depth, nlohmann::json::parse_event_t, nlohmann::json&) {
    if (depth > 1) throw UserError(what + "nests arrays or objects; " + form);
    return true;
  };
  nlohmann::json root;
  try {
    root = nlohmann::json::parse(json_text, flat);
  } catch (const nlohmann::json::exception& e) {  // parse_error, or out_of_range for 1e999
    throw UserError(what + "not valid JSON (" + quote_input(e.what(), 160) + ")");
  }
  if (!root.is_object()) throw UserError(what + "is not a JSON object; " + form);
  NodeCosts costs;
  for (auto it = root.begin(); it != root.end(); ++it) {
    double* f = field(costs, it.key());
    if (f == nullptr) {
      throw UserError(what + quote_input(it.key()) +
                      " is not a known key (accepted: " + key_list() + ")");
    }
    const nlohmann::json& v = it.value();
    if (!v.is_number()) {
      throw UserError(what + it.key() + " must be a number of seconds >= 0, got " +
                      std::string(v.type_name()));
    }
    const double d = v.get<double>();
    if (!std::isfinite(d) || d < 0.0) {
      throw UserError(what + it.key() + " must be a finite number of seconds >= 0, got " +
                      quote_input(v.dump()));
    }
    *f = d;
  }
  for (const char* k : kKeys) {
    if (!root.contains(k)) throw UserError(what + k + " is missing; " + form);
  }
  return costs;
}

std::optional<NodeModel> preset_node_model(std::string_view name) {
  NodeModel m;
  m.name = std::string(name);
  if (name == "host") return m;
  if (name != "i860") return std::nullopt;
  m.measured = false;
  m.costs = i860_costs();
  return m;
}

}  // namespace deltacast
