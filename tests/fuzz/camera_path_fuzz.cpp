// Fuzz target: the keyframed camera-path parser, then the cameras it interpolates (every frame's
// camera is built from the keys the parser accepted).
#include <cmath>
#include <string>

#include "deltacast/camera_path.h"
#include "deltacast/check.h"
#include "fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const deltacast::CameraPath path = deltacast::parse_camera_path(text, "fuzz.path");
    DELTACAST_CHECK(!path.keys.empty());
    for (std::size_t i = 1; i < path.keys.size(); ++i) {
      DELTACAST_CHECK(path.keys[i].time > path.keys[i - 1].time);
    }
    const deltacast::CameraSpec base;
    for (int frame = 0; frame < 5; ++frame) {
      const deltacast::CameraSpec c = deltacast::camera_path_frame(path, frame, 5, base);
      DELTACAST_CHECK(std::isfinite(c.eye.x) && std::isfinite(c.look_at.y) &&
                      std::isfinite(c.up.z) && std::isfinite(c.fovy_deg));
    }
  } catch (const deltacast::UserError&) {
  }
  return 0;
}
