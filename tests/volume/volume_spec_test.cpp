#include "deltacast/volume_spec.h"

#include <string>

#include <gtest/gtest.h>

#include "deltacast/check.h"

namespace deltacast {
namespace {

TEST(ParseGaussianSpec, AcceptsTheThreeForms) {
  EXPECT_EQ(parse_gaussian_spec("gaussian").dims, glm::ivec3(128));
  EXPECT_EQ(parse_gaussian_spec("gaussian:64").dims, glm::ivec3(64));
  EXPECT_EQ(parse_gaussian_spec("gaussian:1").dims, glm::ivec3(1));
  EXPECT_EQ(parse_gaussian_spec("gaussian:32x16x8").dims, glm::ivec3(32, 16, 8));
  EXPECT_EQ(parse_gaussian_spec("gaussian:512x512x512").dims, glm::ivec3(512));
  EXPECT_EQ(parse_gaussian_spec("gaussian:65536").dims, glm::ivec3(65536));
}

TEST(ParseGaussianSpec, RefusesZeroNegativeAndGarbageInOneLine) {
  for (const std::string text : {"gaussian:",
                                 "gaussian:0",
                                 "gaussian:-4",
                                 "gaussian:+4",
                                 "gaussian: 4",
                                 "gaussian:4 ",
                                 "gaussian:abc",
                                 "gaussian:4x4",
                                 "gaussian:4x4x4x4",
                                 "gaussian:4x0x4",
                                 "gaussian:4x4x",
                                 "gaussian:x4x4",
                                 "gaussian:65537",
                                 "gaussian:99999999999999",
                                 "gaussian:1.5",
                                 "gaussian:4X4X4",
                                 "gaussianx",
                                 "Gaussian",
                                 "",
                                 "volume.nrrd"}) {
    try {
      parse_gaussian_spec(text);
      ADD_FAILURE() << "accepted '" << text << "'";
    } catch (const UserError& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.find('\n'), std::string::npos) << m;
      EXPECT_NE(m.find("--volume " + text + ":"), std::string::npos) << m;
      EXPECT_NE(m.find("gaussian:XxYxZ"), std::string::npos) << m;
    }
  }
}

TEST(NamesGaussianVolume, TellsTheAnalyticVolumeFromAFile) {
  EXPECT_TRUE(names_gaussian_volume("gaussian"));
  EXPECT_TRUE(names_gaussian_volume("gaussian:64"));
  EXPECT_TRUE(names_gaussian_volume("gaussian:junk"));
  EXPECT_FALSE(names_gaussian_volume("gaussian.nrrd"));
  EXPECT_FALSE(names_gaussian_volume("data/head.raw"));
  EXPECT_FALSE(names_gaussian_volume(""));
}

}  // namespace
}  // namespace deltacast
