#include "deltacast/sim_options.h"

#include <array>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "deltacast/check.h"

namespace deltacast {
namespace {

SimParseResult parse(const std::vector<const char*>& args) {
  std::array<const char*, 32> argv{"deltacast-sim"};
  std::size_t argc = 1;
  for (const char* a : args) argv.at(argc++) = a;
  return parse_sim_options(static_cast<int>(argc), argv.data());
}

TEST(ParseAngleList, RangesAndLists) {
  EXPECT_EQ(parse_angle_list("0:10:1").size(), 11u);
  const std::vector<double> tenths = parse_angle_list("0:1:0.1");
  ASSERT_EQ(tenths.size(), 11u);
  EXPECT_NEAR(tenths.back(), 1.0, 1e-12);
  EXPECT_EQ(parse_angle_list("0:90:25"), (std::vector<double>{0, 25, 50, 75}));
  EXPECT_EQ(parse_angle_list("-5:5:5"), (std::vector<double>{-5, 0, 5}));
  EXPECT_EQ(parse_angle_list("7"), (std::vector<double>{7}));
  EXPECT_EQ(parse_angle_list("0,15,30"), (std::vector<double>{0, 15, 30}));
  for (const char* bad :
       {"", "0:10", "a:b:c", "10:0:1", "0:10:0", "0:10:-1", "0,,1", "1x", "0:1e9:1e-3", "nan"}) {
    EXPECT_THROW(parse_angle_list(bad), UserError) << bad;
  }
}

TEST(ParseSimOptions, ObjectAndImage) {
  const SimOptions o = parse({"object", "--subsets", "shaft", "--n", "16", "--rotation", "2d",
                              "--angles", "0:90:5", "--data", "32", "--screen", "64"})
                           .options;
  EXPECT_EQ(o.experiment, SimExperiment::kObjectPartition);
  EXPECT_EQ(o.shape, SubsetShape::kShaft);
  EXPECT_EQ(o.n, 16);
  EXPECT_EQ(o.rotation, RotationKind::k2d);
  EXPECT_EQ(o.angles_deg.size(), 19u);
  EXPECT_EQ(o.data_voxels, 32);
  EXPECT_EQ(o.screen_px, 64);
  EXPECT_EQ(o.view, SimView::kFace);
  EXPECT_EQ(parse({"object", "--view", "whole"}).options.view, SimView::kWhole);
  const SimOptions i = parse({"image", "--subsets", "slab", "--n", "2", "--rotation", "y"}).options;
  EXPECT_EQ(i.experiment, SimExperiment::kImagePartition);
  EXPECT_EQ(i.rotation, RotationKind::kAboutY);
  EXPECT_TRUE(parse({"--help"}).exit_now);
}

// Each option is bound to its typed field: names without regard to case (and a shape's plural),
// numbers checked as they are read, and --help winning over a refused value.
TEST(ParseSimOptions, TypedAsTheCommandLineIsRead) {
  const SimOptions o =
      parse({"object", "--subsets", "Slabs", "--rotation", "2D", "--view", "WHOLE"}).options;
  EXPECT_EQ(o.shape, SubsetShape::kSlab);
  EXPECT_EQ(o.rotation, RotationKind::k2d);
  EXPECT_EQ(o.view, SimView::kWhole);
  EXPECT_EQ(parse({"image"}).options.angles_deg.size(), 19u);  // the default 0:90:5
  EXPECT_TRUE(parse({"object", "--data", "0", "--help"}).exit_now);
  try {
    parse({"object", "--data", "2000"});
    ADD_FAILURE() << "--data 2000 accepted";
  } catch (const UserError& e) {
    EXPECT_EQ(std::string(e.what()), "--data 2000 is out of range: give 1 to 1024 voxels");
  }
  try {
    parse({"object", "--view", "wide"});
    ADD_FAILURE() << "--view wide accepted";
  } catch (const UserError& e) {
    EXPECT_EQ(std::string(e.what()), "--view 'wide' is not known: use face or whole");
  }
}

TEST(ParseSimOptions, RefusesBadOptionsWithOneLine) {
  const std::vector<std::vector<const char*>> bad = {
      {},
      {"render"},
      {"object", "--subsets", "cube"},
      {"object", "--rotation", "4d"},
      {"object", "--n", "0"},
      {"object", "--n", "x"},
      {"image", "--screen", "64"},
      {"object", "--data", "4", "--subsets", "slab", "--n", "8"},
      {"object", "--angles", "0:90"},
      {"object", "--bogus"},
      {"object", "image"},
      {"object", "--view", "wide"},
      {"image", "--view", "whole"},
  };
  for (const auto& args : bad) {
    try {
      parse(args);
      ADD_FAILURE() << "accepted " << args.size() << " arguments";
    } catch (const UserError& e) {
      const std::string what = e.what();
      EXPECT_FALSE(what.empty());
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  }
}

TEST(RunSim, OneCsvRowPerAngle) {
  SimOptions o;
  o.experiment = SimExperiment::kImagePartition;
  o.shape = SubsetShape::kSlab;
  o.n = 4;
  o.data_voxels = 16;
  o.angles_deg = {0.0, 90.0};
  std::ostringstream out;
  run_sim(o, out);
  EXPECT_EQ(out.str(),
            "angle_deg,subsets,n,counts,rotation,points,moved,beyond_adjacent,per_node,"
            "max_node_moved\n"
            "0,slab,4,1x4x1,1d,4096,0,0,0,0\n"
            "90,slab,4,1x4x1,1d,4096,3072,1536,768,768\n");
}

}  // namespace
}  // namespace deltacast
