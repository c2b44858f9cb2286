// Transfer-function presets: the embedded table is data/tf/ as shipped, every preset parses over
// [0, 1], gaussian is the built-in function, --tf NAME selects a preset, and presets (not files)
// are fitted to a file volume's range.
#include "deltacast/tf_presets.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "deltacast/options.h"
#include "deltacast/scene.h"

namespace deltacast {
namespace {

std::string read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

TEST(TfPresets, TableIsTheShippedFiles) {
  const auto presets = tf_presets();
  ASSERT_EQ(presets.size(), 4u);
  EXPECT_EQ(tf_preset_names(), "gaussian|ct-bone|ct-skin|mri");
  for (const TfPreset& p : presets) {
    const std::string file = DELTACAST_SOURCE_DIR "/data/tf/" + std::string(p.name) + ".tf";
    EXPECT_EQ(std::string(p.text), read_file(file)) << p.name;
    EXPECT_EQ(find_tf_preset(p.name), &p);
  }
  EXPECT_EQ(find_tf_preset("ct"), nullptr);
  EXPECT_EQ(find_tf_preset(""), nullptr);
}

TEST(TfPresets, EveryPresetSpansZeroToOneAndIsTransparentAtZero) {
  for (const TfPreset& p : tf_presets()) {
    const TransferFunction tf = load_tf_preset(p.name);
    EXPECT_EQ(tf.points().front().value, 0.0f) << p.name;
    EXPECT_EQ(tf.points().back().value, 1.0f) << p.name;
    EXPECT_EQ(tf.evaluate(0.0f).a, 0.0f) << p.name;  // empty space stays skippable
    EXPECT_GT(tf.evaluate(0.9f).a, 0.0f) << p.name;
  }
}

TEST(TfPresets, GaussianIsTheBuiltInFunction) {
  const TransferFunction a = load_tf_preset("gaussian"), b = default_transfer_function();
  ASSERT_EQ(a.points().size(), b.points().size());
  for (std::size_t i = 0; i < a.points().size(); ++i) {
    EXPECT_EQ(a.points()[i].value, b.points()[i].value);
    EXPECT_EQ(a.points()[i].rgba, b.points()[i].rgba);
  }
}

Options parse(const std::vector<std::string>& args) {
  std::vector<const char*> argv{"deltacast"};
  for (const std::string& a : args) argv.push_back(a.c_str());
  Options o = parse_options(static_cast<int>(argv.size()), argv.data()).options;
  open_inputs(o);
  return o;
}

TEST(TfPresets, SelectedByNameAndFittedLikeTheBuiltInFunction) {
  const Options preset = parse({"--mode", "dvr", "--tf", "ct-bone", "--volume", "gaussian:8"});
  EXPECT_EQ(preset.tf_source, TfSource::Preset);
  EXPECT_EQ(preset.render.tf.points().size(), load_tf_preset("ct-bone").points().size());

  // A file volume's data range, as the pipeline finds it.
  ValueRange data;
  data.include(-1024.0f);
  data.include(3071.0f);
  Options file_volume = preset;
  file_volume.volume = "ct.raw";
  const RenderSettings fitted = fit_render_settings(file_volume, data);
  EXPECT_EQ(fitted.tf.points().front().value, -1024.0f);
  EXPECT_EQ(fitted.tf.points().back().value, 3071.0f);
  EXPECT_NEAR(fitted.tf.points()[2].value, -1024.0f + 0.36f * 4095.0f, 0.01f);

  // --tf-range wins over the data range.
  file_volume.tf_range = glm::vec2(0.0f, 100.0f);
  EXPECT_EQ(fit_render_settings(file_volume, data).tf.points().back().value, 100.0f);

  // The analytic volumes use a preset as written, as they use the built-in function.
  EXPECT_EQ(fit_render_settings(preset, data).tf.points().back().value, 1.0f);

  // A file named with --tf is used as written.
  Options own = file_volume;
  own.tf_range.reset();
  own.tf_source = TfSource::File;
  EXPECT_EQ(fit_render_settings(own, data).tf.points().back().value, 1.0f);
}

}  // namespace
}  // namespace deltacast
