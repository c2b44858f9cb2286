#include "deltacast/tf_presets.h"

#include "deltacast/check.h"

namespace deltacast {

const TfPreset* find_tf_preset(std::string_view name) {
  for (const TfPreset& p : tf_presets()) {
    if (name == p.name) return &p;
  }
  return nullptr;
}

std::string tf_preset_names() {
  std::string names;
  for (const TfPreset& p : tf_presets()) {
    if (!names.empty()) names += '|';
    names += p.name;
  }
  return names;
}

TransferFunction load_tf_preset(std::string_view name) {
  const TfPreset* preset = find_tf_preset(name);
  DELTACAST_CHECK(preset != nullptr);
  return parse_transfer_function(preset->text, "preset " + std::string(name));
}

}  // namespace deltacast
