// Built-in transfer-function presets, selected by name with --tf NAME.
//
// Each preset is a transfer-function file of data/tf/ (the format of transfer_function.h) with its
// control-point values normalized to [0, 1]; the files are embedded in the binary at build time,
// so an installed deltacast needs no source tree. Like the built-in function they are stretched
// onto the data's value range for file volumes (or onto --tf-range), see fit_render_settings().
#pragma once

#include <span>
#include <string>
#include <string_view>

#include "deltacast/transfer_function.h"

namespace deltacast {

struct TfPreset {
  const char* name;
  const char* text;  // the file's contents
};

// Every preset in a fixed order: gaussian, ct-bone, ct-skin, mri (generated from data/tf/).
std::span<const TfPreset> tf_presets();

// The preset called `name`, or nullptr.
const TfPreset* find_tf_preset(std::string_view name);

// "gaussian|ct-bone|ct-skin|mri", for help texts and error lines.
std::string tf_preset_names();

// The parsed preset; `name` must be a preset's name.
TransferFunction load_tf_preset(std::string_view name);

}  // namespace deltacast
