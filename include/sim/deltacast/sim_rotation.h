// The rotations of the paper's redistribution experiments (Secs. 4.2.1 and 4.3.1).
//
// Angles are in degrees; matrices act on column vectors in the screen-aligned frame of
// sim_subsets.h (x right, y up, z towards the viewer) and turn the data about the volume centre.
// A product is applied right to left: the first-named rotation acts first.
#pragma once

#include <string_view>

#include <glm/glm.hpp>

#include "deltacast/enum_names.h"

namespace deltacast {

enum class RotationKind {
  kAboutX,  // the angle about x only
  kAboutY,  // the angle about y only
  kAboutZ,  // the angle about z only
  k1d,      // the paper's 1D rotation: about the horizontal axis x
  k2d,      // the paper's 2D rotation; differs between the two experiments, see below
  k3d,      // the angle about x, then y, then z
};

inline constexpr EnumTable<RotationKind, 6> kRotationKinds{"rotation",
                                                           {{{RotationKind::k1d, "1d"},
                                                             {RotationKind::k2d, "2d"},
                                                             {RotationKind::k3d, "3d"},
                                                             {RotationKind::kAboutX, "x"},
                                                             {RotationKind::kAboutY, "y"},
                                                             {RotationKind::kAboutZ, "z"}}}};

// "x", "y", "z", "1d", "2d", "3d".
const char* rotation_kind_name(RotationKind kind);
// Accepts the names above without regard to case; throws UserError naming the value otherwise.
RotationKind parse_rotation_kind(std::string_view text);

// Right-handed rotation by angle_deg about coordinate axis 0 (x), 1 (y) or 2 (z).
glm::dmat3 axis_rotation(int axis, double angle_deg);

// Object partition (Figs. 10-12): k2d is a constant 90 degrees about the vertical axis y followed
// by the angle about the horizontal axis x (the paper's worst case for shafts: the shafts then lie
// along the rotation axis, so every ray crosses them).
glm::dmat3 object_partition_rotation(RotationKind kind, double angle_deg);

// Image partition with dynamic data (Figs. 7-9): k2d is the angle about x and then about z, the
// two axes lying in the plane of the slabs (the paper's worst case for slabs, equivalent to 3D).
glm::dmat3 image_partition_rotation(RotationKind kind, double angle_deg);

}  // namespace deltacast
