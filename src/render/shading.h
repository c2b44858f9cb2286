// Internal to deltacast::render: Blinn-Phong with a headlight, shared by isosurfaces and shaded
// dvr. The light sits at the eye, so for a ray of world direction d the light direction is
// l = -d and the half vector is l itself. The normal is the normalized negative gradient of the
// interpolated field (world units), turned toward the light (two-sided), so |n.l| is what both the
// diffuse and the specular terms see:
//   diffuse term  = diffuse * |n.l|,  specular term = specular * |n.l|^shininess.
// A surface colour c is lit as c * (ambient + diffuse term) + specular term (white light).
#pragma once

#include <algorithm>
#include <cmath>

#include <glm/glm.hpp>

#include "deltacast/ray_caster.h"

namespace deltacast::detail {

// What the headlight gives a point: the factor of its colour and the white specular term.
struct LightTerms {
  float colour = 1.0f;    // ambient + diffuse * |n.l|
  float specular = 0.0f;  // specular * |n.l|^shininess
};

// |n.l| for a gradient, with the light direction `light` (unit length). A gradient of zero (or too
// large to normalize) has no direction: -1 then, which the callers treat on their own.
inline float facing_light(const glm::vec3& gradient, const glm::vec3& light) {
  const float len = glm::length(gradient);
  if (!(len > 0.0f) || !std::isfinite(len)) return -1.0f;
  glm::vec3 n = -gradient / len;
  if (glm::dot(n, light) < 0.0f) n = -n;  // two-sided
  return std::max(glm::dot(n, light), 0.0f);
}

// The isosurface's colour (not premultiplied, clamped to 1): a zero gradient is lit as a surface
// facing the light.
inline glm::vec3 shade_surface(const glm::vec3& gradient, const glm::vec3& ray_dir,
                               const IsoSettings& iso) {
  const glm::vec3 light = -ray_dir;
  float diffuse = facing_light(gradient, light);
  if (diffuse < 0.0f) diffuse = std::max(glm::dot(light, light), 0.0f);
  const float specular = std::pow(diffuse, iso.shininess);
  const glm::vec3 c =
      iso.colour * (iso.ambient + iso.diffuse * diffuse) + glm::vec3(iso.specular * specular);
  return glm::min(c, glm::vec3(1.0f));
}

// Below this |n.l| the highlight |n.l|^shininess is under 2^-24, less than a float colour of
// about 1 can hold: dvr_light_terms takes it as zero there, and saves the power's cost.
inline float specular_floor(float shininess) {
  return std::exp2(-24.0f / shininess);
}

// The terms for a dvr sample: a zero gradient (homogeneous material, no surface to face anything;
// also one whose square underflows or overflows) gets ambient + diffuse and no highlight.
inline LightTerms dvr_light_terms(const glm::vec3& gradient, const glm::vec3& ray_dir,
                                  const IsoSettings& w, float floor) {
  // |n.l| = |g.l| / |g|, with one division (the light has unit length).
  const float len2 = glm::dot(gradient, gradient);
  if (!(len2 > 0.0f) || !std::isfinite(len2)) return {w.ambient + w.diffuse, 0.0f};
  const float d = std::min(std::abs(glm::dot(gradient, ray_dir)) / std::sqrt(len2), 1.0f);
  return {w.ambient + w.diffuse * d, d < floor ? 0.0f : w.specular * std::pow(d, w.shininess)};
}

// A premultiplied sample (rgb = colour * alpha) lit by `t`: rgb * colour factor + alpha * specular,
// clamped to alpha so that it stays a valid premultiplied colour (colour <= 1). Alpha is unchanged,
// so whatever was transparent stays exactly zero and opacity-driven skips and termination are the
// same shaded or not.
inline glm::vec4 light_premultiplied(const glm::vec4& s, const LightTerms& t) {
  const glm::vec3 rgb =
      glm::min(glm::vec3(s) * t.colour + glm::vec3(s.a * t.specular), glm::vec3(s.a));
  return {rgb, s.a};
}

}  // namespace deltacast::detail
