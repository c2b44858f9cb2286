#include "deltacast/transfer_function.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "deltacast/check.h"
#include "deltacast/input_file.h"
#include "deltacast/quote.h"

namespace deltacast {

namespace {
bool in_unit(float v) {
  return v >= 0.0f && v <= 1.0f;
}
}  // namespace

TransferFunction::TransferFunction(std::vector<TfPoint> points, const std::string& source_name)
    : points_(std::move(points)) {
  if (points_.empty()) {
    throw UserError(source_name +
                    ": transfer function has no control points: give lines of "
                    "'value red green blue opacity'");
  }
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const TfPoint& p = points_[i];
    if (!std::isfinite(p.value)) {
      throw UserError(source_name + ": control point " + std::to_string(i + 1) +
                      " has a value that is not a finite number");
    }
    for (int c = 0; c < 4; ++c) {
      if (!in_unit(p.rgba[c])) {
        std::ostringstream s;
        s << source_name << ": control point " << i + 1 << " (value " << p.value << ") has "
          << (c < 3 ? "a colour" : "an opacity") << " of " << p.rgba[c]
          << ": channels must be in [0, 1]";
        throw UserError(s.str());
      }
    }
    if (i > 0 && !(p.value > points_[i - 1].value)) {
      std::ostringstream s;
      s << source_name << ": control point values must increase, but " << p.value << " follows "
        << points_[i - 1].value;
      throw UserError(s.str());
    }
  }
  // The step table divides by the span and turns positions into indices, so the span must be a
  // finite float well above the smallest one (a narrower span is a table with an infinite scale).
  const float span = points_.back().value - points_.front().value;
  if (points_.size() > 1 && !(span >= kMinTfSpan && span <= kMaxTfSpan)) {
    std::ostringstream s;
    s << source_name << ": the control point values span " << points_.front().value << " to "
      << points_.back().value << ", "
      << (span < kMinTfSpan ? "too narrow" : "wider than a float holds")
      << ": the span must be from " << kMinTfSpan << " to " << kMaxTfSpan;
    throw UserError(s.str());
  }
}

glm::vec4 TransferFunction::evaluate(float value) const {
  if (value <= points_.front().value) return points_.front().rgba;
  if (value >= points_.back().value) return points_.back().rgba;
  std::size_t i = 1;
  while (points_[i].value < value) ++i;
  const TfPoint& a = points_[i - 1];
  const TfPoint& b = points_[i];
  const float f = (value - a.value) / (b.value - a.value);
  return a.rgba + f * (b.rgba - a.rgba);
}

bool TransferFunction::transparent_over(float lo, float hi) const {
  // Opacity is piecewise linear, so it is zero over [lo, hi] exactly when it is zero at lo, at hi
  // and at every control point in between.
  if (evaluate(lo).a != 0.0f || evaluate(hi).a != 0.0f) return false;
  for (const TfPoint& p : points_) {
    if (p.value > lo && p.value < hi && p.rgba.a != 0.0f) return false;
  }
  return true;
}

TransferFunction parse_transfer_function(const std::string& text, const std::string& source_name) {
  std::istringstream in(text);
  std::string line;
  std::vector<TfPoint> points;
  std::optional<float> unit;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    std::istringstream fields(line);
    std::string first;
    if (!(fields >> first)) continue;
    const std::string where = source_name + ":" + std::to_string(line_no);
    if (first == "unit") {
      float u = 0.0f;
      std::string extra;
      if (!(fields >> u) || (fields >> extra) || !(u > 0.0f) || !std::isfinite(u)) {
        throw UserError(where + ": 'unit' needs one positive distance in world units");
      }
      unit = u;
      continue;
    }
    TfPoint p;
    std::istringstream all(line);
    std::string extra;
    if (!(all >> p.value >> p.rgba.r >> p.rgba.g >> p.rgba.b >> p.rgba.a) || (all >> extra)) {
      throw UserError(where + ": expected 'value red green blue opacity' (5 numbers), got " +
                      quote_input(line));
    }
    points.push_back(p);
  }
  TransferFunction tf(std::move(points), source_name);
  tf.unit_distance = unit;
  return tf;
}

TransferFunction load_transfer_function(const std::string& path) {
  return parse_transfer_function(read_regular_file(path, "--tf"), path);
}

TransferFunction default_transfer_function() {
  return TransferFunction(
      {
          {0.00f, {0.00f, 0.00f, 0.00f, 0.00f}},
          {0.10f, {0.10f, 0.20f, 0.60f, 0.00f}},
          {0.25f, {0.15f, 0.35f, 0.90f, 0.04f}},
          {0.45f, {0.95f, 0.55f, 0.15f, 0.25f}},
          {0.70f, {1.00f, 0.85f, 0.55f, 0.60f}},
          {1.00f, {1.00f, 1.00f, 0.95f, 0.90f}},
      },
      "built-in transfer function");
}

StepTable::StepTable(const TransferFunction& tf, float step_world, float unit_distance,
                     int entries) {
  DELTACAST_CHECK_GE(entries, 2);
  DELTACAST_CHECK(step_world > 0.0f && unit_distance > 0.0f);
  const float lo = tf.points().front().value;
  const float hi = tf.points().back().value;
  const float span = hi > lo ? hi - lo : 1.0f;
  lo_ = lo;
  scale_ = static_cast<float>(entries - 1) / span;
  // The transfer function's own span check keeps the scale finite, so no position is NaN.
  DELTACAST_CHECK(std::isfinite(scale_) && scale_ > 0.0f);
  last_ = static_cast<float>(entries - 1);
  table_.resize(static_cast<std::size_t>(entries));
  const double exponent = static_cast<double>(step_world) / static_cast<double>(unit_distance);
  for (int i = 0; i < entries; ++i) {
    const float v = lo + span * static_cast<float>(i) / static_cast<float>(entries - 1);
    const glm::vec4 c = tf.evaluate(v);
    const float a =
        c.a == 0.0f ? 0.0f
                    : static_cast<float>(1.0 - std::pow(1.0 - static_cast<double>(c.a), exponent));
    table_[static_cast<std::size_t>(i)] = glm::vec4(glm::vec3(c) * a, a);
  }
  nonzero_before_.assign(table_.size() + 1, 0);
  for (std::size_t i = 0; i < table_.size(); ++i) {
    nonzero_before_[i + 1] = nonzero_before_[i] + (table_[i] != glm::vec4(0.0f) ? 1 : 0);
  }
  // Interpolating at the last entry reads it twice with weight 0 on the second, as before the
  // copy existed, so results are unchanged.
  table_.push_back(table_.back());
  const auto zero = [this](int i) {
    return table_[static_cast<std::size_t>(i)] == glm::vec4(0.0f);
  };
  clear_below_ = 0;
  while (clear_below_ < entries && zero(clear_below_) && zero(clear_below_ + 1)) ++clear_below_;
}

bool StepTable::transparent_over(float lo, float hi) const {
  if (!(lo <= hi) || table_.empty()) return false;
  // lookup's position in the table is monotone in the value, so the entries read for values in
  // [lo, hi] lie between the lower entry at lo and the upper entry at hi. A position that is a
  // whole number (a value clamped onto the table's first or last entry, or one on an entry) gives
  // weight 0 to the entry after it, which then adds exactly nothing: the transparent stretch below
  // a table that starts at the transfer function's knee is skipped too.
  const auto position = [this](float v) {
    const float x = (v - lo_) * scale_;
    return x < 0.0f ? 0.0f : (x > last_ ? last_ : x);
  };
  const int last = entries() - 1;
  const int i = static_cast<int>(position(lo));
  const float x_hi = position(hi);
  const int i_hi = static_cast<int>(x_hi);
  const int j = std::min(static_cast<float>(i_hi) < x_hi ? i_hi + 1 : i_hi, last);
  return nonzero_before_[static_cast<std::size_t>(j) + 1] ==
         nonzero_before_[static_cast<std::size_t>(i)];
}

}  // namespace deltacast
