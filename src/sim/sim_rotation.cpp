#include "deltacast/sim_rotation.h"

#include <cmath>
#include <numbers>
#include <string>

#include "deltacast/check.h"

namespace deltacast {

const char* rotation_kind_name(RotationKind kind) {
  return name_of(kRotationKinds, kind).data();  // the table's names are string literals
}

RotationKind parse_rotation_kind(std::string_view text) {
  return parse_enum(kRotationKinds, text, "--rotation");
}

glm::dmat3 axis_rotation(int axis, double angle_deg) {
  DELTACAST_CHECK(axis >= 0 && axis < 3);
  const double a = angle_deg * std::numbers::pi / 180.0;
  // Exact at multiples of 90 degrees, so quarter turns map the lattice onto itself exactly.
  double c = std::cos(a);
  double s = std::sin(a);
  const double quarter_turns = angle_deg / 90.0;
  if (quarter_turns == std::round(quarter_turns)) {
    const long q = ((std::lround(quarter_turns) % 4) + 4) % 4;
    const double cs[4][2] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
    c = cs[q][0];
    s = cs[q][1];
  }
  const int u = (axis + 1) % 3;
  const int v = (axis + 2) % 3;
  glm::dmat3 m(1.0);
  // glm is column-major: m[column][row].
  m[u][u] = c;
  m[v][u] = -s;
  m[u][v] = s;
  m[v][v] = c;
  return m;
}

namespace {

glm::dmat3 common_rotation(RotationKind kind, double angle_deg) {
  switch (kind) {
    case RotationKind::kAboutX:
    case RotationKind::k1d:
      return axis_rotation(0, angle_deg);
    case RotationKind::kAboutY:
      return axis_rotation(1, angle_deg);
    case RotationKind::kAboutZ:
      return axis_rotation(2, angle_deg);
    case RotationKind::k3d:
      return axis_rotation(2, angle_deg) * axis_rotation(1, angle_deg) *
             axis_rotation(0, angle_deg);
    case RotationKind::k2d:
      break;
  }
  DELTACAST_CHECK(false);
  return glm::dmat3(1.0);
}

}  // namespace

glm::dmat3 object_partition_rotation(RotationKind kind, double angle_deg) {
  if (kind == RotationKind::k2d) return axis_rotation(0, angle_deg) * axis_rotation(1, 90.0);
  return common_rotation(kind, angle_deg);
}

glm::dmat3 image_partition_rotation(RotationKind kind, double angle_deg) {
  if (kind == RotationKind::k2d) return axis_rotation(2, angle_deg) * axis_rotation(0, angle_deg);
  return common_rotation(kind, angle_deg);
}

}  // namespace deltacast
