// Writing frames: OpenEXR (premultiplied RGBA, half or float) and a PNG preview.
//
// Files are written under a temporary name in the same folder and renamed into place, so a run
// that fails never leaves a half-written image behind. Failures throw UserError naming the path.
// OpenEXR and libpng stay inside image_io.cpp.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "deltacast/image.h"
#include "deltacast/options.h"

namespace deltacast {

using Attributes = std::vector<std::pair<std::string, std::string>>;

// `frame` covers the display window {0, 0, W, H}. Attributes become EXR string attributes.
void write_exr(const std::string& path, const Image& frame, ExrPixelType type,
               const Attributes& attributes);

// A local image inside the full display window: the EXR data window is the image's rect.
void write_exr_window(const std::string& path, const Image& image, int display_width_px,
                      int display_height_px, ExrPixelType type, const Attributes& attributes);

// Premultiplied RGBA composited over black, sRGB-encoded, 8-bit RGB.
void write_png(const std::string& path, const Image& frame);

// Reads an EXR's RGBA channels (data window as the rect) and its string attributes.
Image read_exr(const std::string& path, Attributes* attributes = nullptr);

// Makes the folder that will hold `path` (and its parents) and checks it can be written to,
// before any work is done. Throws UserError naming the option and the reason.
void prepare_output_path(const std::string& path, const std::string& option);

// Writes a text file through a temporary name and a rename.
void write_text_file(const std::string& path, const std::string& text);

}  // namespace deltacast
