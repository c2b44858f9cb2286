// Piecewise-linear RGBA transfer function over the scalar value, for direct volume rendering.
//
// Control points (value, r, g, b, opacity) with strictly increasing values; between points each
// channel is interpolated linearly, outside them the end points hold. Colours are not
// premultiplied. Opacity is the opacity of a slab `unit_distance` thick (world units), as VTK's
// ScalarOpacityUnitDistance: a step of length dt gets alpha = 1 - (1 - opacity)^(dt / unit).
//
// File format (text, one control point per line, '#' starts a comment, blank lines ignored):
//   # value  red  green  blue  opacity
//   0.10     0.0  0.2    0.8   0.0
//   0.50     1.0  0.6    0.1   0.4
// with every channel in [0, 1] and values strictly increasing. A line "unit DISTANCE" sets the
// unit distance (world units); without it the renderer's default applies.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace deltacast {

// The span of a transfer function's values (last minus first control point) must lie in
// [kMinTfSpan, kMaxTfSpan]: the step table's scale is (entries - 1) / span, finite only there.
inline constexpr float kMinTfSpan = 1e-30f;
inline constexpr float kMaxTfSpan = 3.4e38f;

struct TfPoint {
  float value = 0.0f;
  glm::vec4 rgba{0.0f};  // colour and opacity per unit distance
};

class TransferFunction {
 public:
  TransferFunction() = default;
  // Throws UserError (naming `source_name`) when points are empty, unordered or out of range, or
  // their values span less than kMinTfSpan or more than kMaxTfSpan.
  TransferFunction(std::vector<TfPoint> points, const std::string& source_name);

  const std::vector<TfPoint>& points() const { return points_; }
  glm::vec4 evaluate(float value) const;
  // True when opacity is zero for every value in [lo, hi]: what lets empty space be skipped.
  bool transparent_over(float lo, float hi) const;

  std::optional<float> unit_distance;  // from the file, if it gave one

 private:
  std::vector<TfPoint> points_;
};

TransferFunction parse_transfer_function(const std::string& text, const std::string& source_name);
TransferFunction load_transfer_function(const std::string& path);
// For the analytic volumes (values about 0..1.5): faint blue haze at low values, orange at 0.5,
// near-white dense cores.
TransferFunction default_transfer_function();

// The transfer function sampled for one step length: premultiplied colour and step-corrected alpha
// in a table over [lo, hi] with linear interpolation between entries. Entries whose opacity is zero
// stay exactly zero, so skipping transparent ranges changes nothing.
class StepTable {
 public:
  StepTable() = default;
  StepTable(const TransferFunction& tf, float step_world, float unit_distance, int entries = 4096);

  glm::vec4 lookup(float value) const {
    const Entry e = entry(value);
    const glm::vec4& a = table_[static_cast<std::size_t>(e.i)];
    const glm::vec4& b = table_[static_cast<std::size_t>(e.i) + 1];
    return a + e.f * (b - a);
  }

  // Where lookup(value) reads: entries i and i + 1 (the table holds a copy of its last entry
  // past the end, so i + 1 is always there and interpolation from the last entry stays on it),
  // weight f of entry i + 1. For callers that interpolate with their own vector code.
  struct Entry {
    int i;
    float f;
  };
  Entry entry(float value) const {
    float x = (value - lo_) * scale_;
    x = x < 0.0f ? 0.0f : (x > last_ ? last_ : x);
    const int i = static_cast<int>(x);
    return {i, x - static_cast<float>(i)};
  }
  // entry(value) is x = clamp((value - index_lo()) * index_scale(), 0, index_last()), i = int(x),
  // f = x - i: the constants for callers that find entries with their own vector code.
  float index_lo() const { return lo_; }
  float index_scale() const { return scale_; }
  float index_last() const { return last_; }
  // entries() + 1 premultiplied RGBA entries, 4 floats each.
  const float* data() const { return &table_.front().r; }
  int entries() const { return static_cast<int>(table_.size()) - 1; }

  // True when lookup(v) is exactly (0, 0, 0, 0) for every v in [lo, hi]: every table entry that
  // interpolation can touch there is zero. This, not TransferFunction::transparent_over, is what
  // makes skipping exact, since interpolation between entries reaches a little past a transparent
  // range of the transfer function. False for an empty or NaN range. O(1).
  bool transparent_over(float lo, float hi) const;

  // The entries i < clear_below() are the leading stretch of the table from which every lookup
  // (reading entries i and i + 1) is exactly (0, 0, 0, 0), adding nothing to a ray: entries
  // [0, clear_below()] are all zero. 0 when entries 0 and 1 are not both zero.
  int clear_below() const { return clear_below_; }

 private:
  std::vector<glm::vec4> table_;     // entries + 1, the last one repeated
  std::vector<int> nonzero_before_;  // entries [0, i) that are not all zero
  int clear_below_ = 0;
  float lo_ = 0.0f, scale_ = 1.0f, last_ = 0.0f;
};

}  // namespace deltacast
