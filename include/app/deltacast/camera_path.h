// Keyframed camera paths for fly-throughs (--camera-path FILE).
//
// File format (text, one key per line, '#' starts a comment, blank lines ignored):
//   # time  eye_x,eye_y,eye_z  look_x,look_y,look_z  up_x,up_y,up_z  fovy_deg
//   0.0     1.70,1.48,2.68     0.5,0.5,0.5           0,1,0           30
//   1.0     0.51,0.51,0.51     0.28,0.32,0.09        0,1,0           25
// Positions are world coordinates (the volume's box, DESIGN.md); times are in any unit and must
// increase strictly from key to key. The camera is perspective.
//
// Interpolation between keys: eye and look-at follow a Catmull-Rom spline through the keys, with
// non-uniform times (tangent at key i = (p[i+1] - p[i-1]) / (t[i+1] - t[i-1]), one-sided at the
// first and last key), so two keys give a straight line at constant speed; up is the normalized
// linear interpolation of the two keys' ups; fovy is linear. Frame f of K is at time
// t_first + (t_last - t_first) * f / (K - 1) (K = 1: the first key).
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "deltacast/camera.h"

namespace deltacast {

struct CameraKey {
  float time = 0.0f;
  glm::vec3 eye{0.0f};
  glm::vec3 look_at{0.0f};
  glm::vec3 up{0.0f, 1.0f, 0.0f};  // not zero; normalized by the parser
  float fovy_deg = 30.0f;
};

struct CameraPath {
  std::vector<CameraKey> keys;  // at least one, times strictly increasing
};

// Throws UserError with one line naming `source_name` and the line number for malformed keys.
CameraPath parse_camera_path(const std::string& text, const std::string& source_name);
// Throws UserError naming `path` when it cannot be read or is malformed.
CameraPath load_camera_path(const std::string& path);

// The camera at `time` (clamped to the keys' span); image size and projection come from `base`.
CameraSpec camera_at_time(const CameraPath& path, float time, const CameraSpec& base);

// The camera of frame `frame` of `frames` (see the header comment for the frame times).
CameraSpec camera_path_frame(const CameraPath& path, int frame, int frames, const CameraSpec& base);

}  // namespace deltacast
