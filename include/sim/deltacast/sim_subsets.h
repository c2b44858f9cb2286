// The paper's lattice subset shapes (Sec. 2.1, Fig. 5): slabs, shafts and blocks, as grids of
// boxes over a volume, for the serial redistribution simulations of Figs. 7-12.
//
// Pure functions of integers. Axes are the screen's at zero rotation: x to the right, y up, z
// towards the viewer (the view direction is -z). The orientations are chosen so that a zero
// rotation is every shape's best case and a rotation about the horizontal (x) axis is not trivial:
//  - slabs: n slices stacked along y, each spanning all of x and z (counts (1, n, 1)); they contain
//    the view axis and the horizontal rotation axis.
//  - shafts: columns along z (the view axis), an a*b grid over x and y with a >= b the most nearly
//    square factorization of n (counts (a, b, 1)).
//  - blocks: the near-cubic factorization of n as the renderer uses it (counts (bx, by, bz)).
#pragma once

#include <string_view>

#include <glm/glm.hpp>

#include "deltacast/enum_names.h"

namespace deltacast {

enum class SubsetShape { kSlab, kShaft, kBlock };
inline constexpr EnumTable<SubsetShape, 3> kSubsetShapes{"subset shape",
                                                         {{{SubsetShape::kSlab, "slab"},
                                                           {SubsetShape::kShaft, "shaft"},
                                                           {SubsetShape::kBlock, "block"}}}};

// "slab", "shaft", "block".
const char* subset_shape_name(SubsetShape shape);
// Accepts the names above (and their plurals) without regard to case; throws UserError naming the
// value otherwise.
SubsetShape parse_subset_shape(std::string_view text);

// The most nearly square factorization a*b == n with a >= b. For a prime n: (n, 1).
glm::ivec2 near_square_factorization(int n);

// Subset counts along x, y, z for n subsets of the shape (see above). Throws UserError for n < 1.
glm::ivec3 subset_counts(SubsetShape shape, int n);

}  // namespace deltacast
