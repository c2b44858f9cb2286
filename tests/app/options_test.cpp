// parse_options, open_inputs, validate_for_ranks and frame_path: where each value lands, and that
// every bad value is refused with one line naming the option and the value.
#include "deltacast/options.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <string>
#include <vector>

#include "deltacast/check.h"
#include "deltacast/scene.h"
#include "deltacast/version.h"

namespace deltacast {
namespace {

namespace fs = std::filesystem;

ParseResult parse(const std::vector<std::string>& args) {
  std::vector<const char*> argv{"deltacast"};
  for (const std::string& a : args) argv.push_back(a.c_str());
  ParseResult r = parse_options(static_cast<int>(argv.size()), argv.data());
  if (!r.exit_now) open_inputs(r.options);
  return r;
}

Options parse_ok(const std::vector<std::string>& args) {
  return parse(args).options;
}

// The UserError message of parsing `args`; a failure when it parses or throws anything else.
std::string error_of(const std::vector<std::string>& args) {
  try {
    (void)parse(args);
  } catch (const UserError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a UserError: " << e.what();
    return {};
  }
  std::string joined;
  for (const std::string& a : args) joined += " " + a;
  ADD_FAILURE() << "accepted:" << joined;
  return {};
}

std::string validate_error(const std::vector<std::string>& args, int ranks) {
  const Options o = parse_ok(args);
  try {
    validate_for_ranks(o, ranks);
  } catch (const UserError& e) {
    return e.what();
  }
  ADD_FAILURE() << "validate_for_ranks accepted " << ranks << " ranks";
  return {};
}

void expect_mentions(const std::string& message, std::initializer_list<std::string> parts) {
  EXPECT_EQ(message.find('\n'), std::string::npos) << "more than one line: " << message;
  for (const std::string& p : parts) {
    EXPECT_NE(message.find(p), std::string::npos) << "'" << p << "' missing from: " << message;
  }
}

// A scratch folder removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() /
            ("deltacast_options_test." + std::to_string(::getpid()) + "." +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  std::string write(const std::string& name, const std::string& text) const {
    const fs::path p = path_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

TEST(ParseOptions, Defaults) {
  const ParseResult r = parse({});
  EXPECT_FALSE(r.exit_now);
  const Options& o = r.options;
  EXPECT_EQ(o.volume, "gaussian:128");
  EXPECT_EQ(o.dims, glm::ivec3(128));
  EXPECT_TRUE(o.sources_path.empty());
  EXPECT_FALSE(o.blocks.has_value());
  EXPECT_EQ(o.camera.width_px, 256);
  EXPECT_EQ(o.camera.height_px, 256);
  EXPECT_FALSE(o.eye_given);
  EXPECT_FALSE(o.look_at_given);
  EXPECT_EQ(o.camera.up, glm::vec3(0, 1, 0));
  EXPECT_FALSE(o.camera.orthographic);
  EXPECT_FLOAT_EQ(o.camera.fovy_deg, 30.0f);
  EXPECT_EQ(o.frames, 1);
  EXPECT_EQ(o.orbit_deg, 0.0f);
  EXPECT_EQ(o.render.mode, RenderMode::Iso);
  EXPECT_FLOAT_EQ(o.render.art_threshold, 0.98f);
  EXPECT_FLOAT_EQ(o.render.step_vox, 0.5f);
  EXPECT_FALSE(o.render.shade);
  EXPECT_EQ(o.region_px, 0);  // auto
  // 256x256: 16 px (256 regions) up to 16 ranks, then the side shrinks to keep 4 per rank.
  EXPECT_EQ(region_side_px(o, 8), 16);
  EXPECT_EQ(region_side_px(o, 64), 16);
  EXPECT_EQ(region_side_px(o, 216), 8);
  EXPECT_EQ(o.assignment, Assignment::Random);
  EXPECT_EQ(o.seed, 1u);
  // The default transport is a tuning choice; the parsed default must match the struct's.
  const Options struct_defaults;
  EXPECT_EQ(o.exchange, struct_defaults.exchange);
  EXPECT_FALSE(o.redistribution_only);
  EXPECT_EQ(o.mesh_text, "auto");
  EXPECT_EQ(o.topology, Topology::Mesh);
  EXPECT_DOUBLE_EQ(o.machine.link_bytes_per_s, MachineParams{}.link_bytes_per_s);
  EXPECT_DOUBLE_EQ(o.machine.hop_latency_s, MachineParams{}.hop_latency_s);
  EXPECT_DOUBLE_EQ(o.machine.message_overhead_s, MachineParams{}.message_overhead_s);
  EXPECT_EQ(o.network_time, NetworkTime::Auto);
  EXPECT_EQ(o.output, "out/frame.exr");
  EXPECT_FALSE(o.no_output);
  EXPECT_TRUE(o.png.empty());
  EXPECT_EQ(o.exr_type, ExrPixelType::Half);
  EXPECT_TRUE(o.report_path.empty());
  EXPECT_FALSE(o.quiet);
}

TEST(ParseOptions, VolumeAndDecomposition) {
  const Options o = parse_ok({"--volume", "gaussian:32x16x8", "--blocks", "2,2,2"});
  EXPECT_EQ(o.dims, glm::ivec3(32, 16, 8));
  ASSERT_TRUE(o.blocks.has_value());
  EXPECT_EQ(*o.blocks, glm::ivec3(2, 2, 2));
  EXPECT_EQ(parse_ok({"--volume", "gaussian:40"}).dims, glm::ivec3(40));
  EXPECT_EQ(parse_ok({"--volume", "gaussian"}).dims, glm::ivec3(128));
  EXPECT_EQ(*parse_ok({"--blocks", "1,3,5"}).blocks, glm::ivec3(1, 3, 5));
}

TEST(ParseOptions, Camera) {
  const Options o = parse_ok({"--image", "320x200", "--eye", "1,2,3", "--look-at", "0.25,0.5,0.75",
                              "--up", "0,0,1", "--fovy", "45"});
  EXPECT_EQ(o.camera.width_px, 320);
  EXPECT_EQ(o.camera.height_px, 200);
  EXPECT_TRUE(o.eye_given);
  EXPECT_TRUE(o.look_at_given);
  EXPECT_EQ(o.camera.eye, glm::vec3(1, 2, 3));
  EXPECT_EQ(o.camera.look_at, glm::vec3(0.25f, 0.5f, 0.75f));
  EXPECT_EQ(o.camera.up, glm::vec3(0, 0, 1));
  EXPECT_FLOAT_EQ(o.camera.fovy_deg, 45.0f);
  EXPECT_FALSE(o.camera.orthographic);

  const Options ortho = parse_ok({"--ortho", "2.5"});
  EXPECT_TRUE(ortho.camera.orthographic);
  EXPECT_FLOAT_EQ(ortho.camera.ortho_height, 2.5f);

  const Options animated = parse_ok({"--frames", "5", "--orbit", "10"});
  EXPECT_EQ(animated.frames, 5);
  EXPECT_FLOAT_EQ(animated.orbit_deg, 10.0f);
  EXPECT_FLOAT_EQ(parse_ok({"--orbit", "-7.5"}).orbit_deg, -7.5f);
}

TEST(ParseOptions, Rendering) {
  const Options dvr = parse_ok({"--mode", "dvr", "--art", "1", "--step", "1.25"});
  EXPECT_EQ(dvr.render.mode, RenderMode::Dvr);
  EXPECT_FLOAT_EQ(dvr.render.art_threshold, 1.0f);
  EXPECT_FLOAT_EQ(dvr.render.step_vox, 1.25f);
  EXPECT_FALSE(dvr.render.shade);
  EXPECT_TRUE(parse_ok({"--mode", "dvr", "--shade", "on"}).render.shade);
  EXPECT_FALSE(parse_ok({"--mode", "dvr", "--shade", "off"}).render.shade);

  const Options iso = parse_ok({"--iso", "0.3", "--surface-colour", "0.1,0.2,0.3",
                                "--surface-opacity", "0.5", "--ambient", "0.2", "--diffuse", "0.6",
                                "--specular", "0.1", "--shininess", "64", "--art", "0.5"});
  EXPECT_FLOAT_EQ(iso.render.iso.value, 0.3f);
  EXPECT_EQ(iso.render.iso.colour, glm::vec3(0.1f, 0.2f, 0.3f));
  EXPECT_FLOAT_EQ(iso.render.iso.opacity, 0.5f);
  EXPECT_FLOAT_EQ(iso.render.iso.ambient, 0.2f);
  EXPECT_FLOAT_EQ(iso.render.iso.diffuse, 0.6f);
  EXPECT_FLOAT_EQ(iso.render.iso.specular, 0.1f);
  EXPECT_FLOAT_EQ(iso.render.iso.shininess, 64.0f);
  EXPECT_FLOAT_EQ(iso.render.art_threshold, 0.5f);
  EXPECT_FLOAT_EQ(parse_ok({"--opacity-unit", "0.02"}).render.opacity_unit, 0.02f);
}

TEST(ParseOptions, TransferFunctionFile) {
  const TempDir dir;
  const std::string tf = dir.write("good.tf", "# comment\nunit 0.05\n0 0 0 0 0\n1 1 0.5 0 0.8\n");
  const Options o = parse_ok({"--mode", "dvr", "--tf", tf});
  EXPECT_EQ(o.tf_path, tf);
  EXPECT_FLOAT_EQ(o.render.opacity_unit, 0.05f);  // the file's unit, none given on the line
  EXPECT_FLOAT_EQ(o.render.tf.evaluate(1.0f).a, 0.8f);
  // The option wins over the file.
  EXPECT_FLOAT_EQ(parse_ok({"--tf", tf, "--opacity-unit", "0.1"}).render.opacity_unit, 0.1f);
}

TEST(ParseOptions, TransferFunctionPresets) {
  EXPECT_EQ(parse_ok({}).tf_source, TfSource::BuiltIn);
  for (const char* name : {"gaussian", "ct-bone", "ct-skin", "mri"}) {
    const Options o = parse_ok({"--mode", "dvr", "--tf", name});
    EXPECT_EQ(o.tf_source, TfSource::Preset) << name;
    EXPECT_EQ(o.tf_path, name);
  }
  TempDir dir;
  const std::string file = dir.write("mine.tf", "0 0 0 0 0\n1 1 1 1 0.5\n");
  EXPECT_EQ(parse_ok({"--mode", "dvr", "--tf", file}).tf_source, TfSource::File);
  expect_mentions(error_of({"--mode", "dvr", "--tf", "ct-lung"}),
                  {"--tf ct-lung", "neither a preset nor a file", "ct-bone"});
  expect_mentions(error_of({"--mode", "dvr", "--tf", dir.file("missing.tf")}),
                  {"--tf", "missing.tf"});
}

TEST(ParseOptions, CameraPath) {
  TempDir dir;
  const std::string path = dir.write("fly.path",
                                     "0 0.5,0.5,3 0.5,0.5,0.5 0,1,0 30\n"
                                     "1 0.5,0.5,1.2 0.5,0.5,0.5 0,1,0 20\n");
  const Options o = parse_ok({"--camera-path", path, "--frames", "3"});
  ASSERT_TRUE(o.camera_path.has_value());
  EXPECT_EQ(o.camera_path->keys.size(), 2u);
  EXPECT_EQ(o.camera_path_file, path);
  EXPECT_FALSE(parse_ok({}).camera_path.has_value());
  for (const std::vector<std::string>& extra : {std::vector<std::string>{"--orbit", "5"},
                                                {"--eye", "1,2,3"},
                                                {"--look-at", "0,0,0"},
                                                {"--up", "0,0,1"},
                                                {"--fovy", "40"},
                                                {"--ortho", "1"}}) {
    std::vector<std::string> args{"--camera-path", path};
    args.insert(args.end(), extra.begin(), extra.end());
    expect_mentions(error_of(args), {extra[0], "conflicts with --camera-path", "fly.path"});
  }
  expect_mentions(error_of({"--camera-path", dir.file("none.path")}),
                  {"--camera-path", "none.path"});
  const std::string bad = dir.write("bad.path", "0 0.5,0.5,3 0.5,0.5,0.5 0,1,0\n");
  expect_mentions(error_of({"--camera-path", bad}), {"--camera-path", "bad.path", "line 1"});
  // A frame between good keys whose camera is degenerate: eye meets look-at at t = 0.5.
  const std::string meet = dir.write("meet.path",
                                     "0 0,0,1 0,0,0 0,1,0 30\n"
                                     "1 0,0,-1 0,0,0 0,1,0 30\n");
  expect_mentions(error_of({"--camera-path", meet, "--frames", "3"}),
                  {"--camera-path", "meet.path", "frame 1"});
  (void)parse_ok({"--camera-path", meet, "--frames", "2"});
}

TEST(ParseOptions, DumpLocal) {
  TempDir dir;
  EXPECT_EQ(parse_ok({"--dump-local", dir.file("dump/deep")}).dump_local_dir,
            dir.file("dump/deep"));
  EXPECT_FALSE(fs::exists(dir.file("dump")));  // created by the frame loop, not by parsing
  const std::string blocker = dir.write("blocker", "a file\n");
  expect_mentions(error_of({"--dump-local", blocker}), {"--dump-local", "blocker", "not a folder"});
  expect_mentions(error_of({"--dump-local", blocker + "/dump"}),
                  {"--dump-local", "blocker", "cannot create"});
}

// parse_options reads no file: every file an option names is read by open_inputs, which refuses
// a missing one naming its option, the sources and the volume first.
TEST(ParseOptions, ParsingOpensNoFile) {
  const TempDir dir;
  const std::vector<std::string> args{
      "--volume", dir.file("gone.nrrd"), "--mode",        "dvr",
      "--tf",     dir.file("gone.tf"),   "--camera-path", dir.file("gone.path"),
      "--node",   dir.file("gone.json"), "--dump-local",  dir.file("gone/dump")};
  std::vector<const char*> argv{"deltacast"};
  for (const std::string& a : args) argv.push_back(a.c_str());
  ParseResult parsed = parse_options(static_cast<int>(argv.size()), argv.data());
  Options& o = parsed.options;
  EXPECT_EQ(o.volume_source, nullptr);
  EXPECT_FALSE(o.camera_path.has_value());
  EXPECT_TRUE(o.node.measured);  // the file is not read yet
  try {
    open_inputs(o);
    ADD_FAILURE() << "open_inputs accepted a missing volume";
  } catch (const UserError& e) {
    expect_mentions(e.what(), {"gone.nrrd", "cannot open"});
  }
  // Once open, the volume is kept for build_scene and its header describes it.
  Options gaussian = parse_ok({"--volume", "gaussian:12x10x8"});
  ASSERT_NE(gaussian.volume_source, nullptr);
  EXPECT_EQ(gaussian.volume_source->grid().dims, glm::ivec3(12, 10, 8));
  EXPECT_EQ(gaussian.dims, glm::ivec3(12, 10, 8));
  // build_scene reads the blocks from that source: --volume is not opened again.
  gaussian.volume = dir.file("gone.nrrd");
  const RankScene scene = build_scene(gaussian, 0, 1);
  EXPECT_EQ(scene.voxels.values().size(), std::size_t{12 * 10 * 8});
}

TEST(ParseOptions, SourcesFile) {
  const TempDir dir;
  const std::string json = dir.write(
      "sources.json", R"({"points": [{"centre": [0.5, 0.5, 0.5], "amplitude": 1, "sigma": 0.1}]})");
  EXPECT_EQ(parse_ok({"--sources", json}).sources_path, json);
}

TEST(ParseOptions, Redistribution) {
  const Options o = parse_ok({"--region", "32", "--assign", "interleaved", "--seed", "7",
                              "--exchange", "p2p", "--redistribution-only"});
  EXPECT_EQ(o.region_px, 32);
  EXPECT_EQ(o.assignment, Assignment::Interleaved);
  EXPECT_EQ(o.seed, 7u);
  EXPECT_EQ(o.exchange, ExchangeMethod::PointToPoint);
  EXPECT_TRUE(o.redistribution_only);
  EXPECT_EQ(parse_ok({"--assign", "contiguous"}).assignment, Assignment::Contiguous);
  EXPECT_EQ(parse_ok({"--assign", "random"}).assignment, Assignment::Random);
  EXPECT_EQ(parse_ok({"--exchange", "alltoallv"}).exchange, ExchangeMethod::Alltoallv);
  EXPECT_EQ(parse_ok({}).composite.scheme, CompositeScheme::Direct);
  EXPECT_EQ(parse_ok({"--composite", "binary-swap"}).composite.scheme, CompositeScheme::BinarySwap);
  EXPECT_EQ(parse_ok({"--composite", "radix-k:2,4"}).composite.factors, (std::vector<int>{2, 4}));
  // A region as large as the image's longer side is still one region.
  EXPECT_EQ(parse_ok({"--image", "100x256", "--region", "256"}).region_px, 256);
  // An explicit side holds whatever the rank count; auto follows it.
  EXPECT_EQ(region_side_px(o, 216), 32);
  const Options automatic = parse_ok({"--image", "128x128", "--region", "auto"});
  EXPECT_EQ(automatic.region_px, 0);
  EXPECT_EQ(region_side_px(automatic, 216), 4);
}

TEST(ParseOptions, Algorithm) {
  EXPECT_EQ(parse_ok({}).algorithm, Algorithm::Object);
  EXPECT_EQ(parse_ok({}).cache_bytes, 0u);
  const Options o = parse_ok({"--algorithm", "image", "--cache", "18446744073709551615"});
  EXPECT_EQ(o.algorithm, Algorithm::Image);
  EXPECT_EQ(o.cache_bytes, 18446744073709551615u);
  EXPECT_TRUE(o.warnings.empty());
  // Options the other algorithm has no use for: a warning line each.
  const Options cache_only = parse_ok({"--cache", "1000"});
  ASSERT_EQ(cache_only.warnings.size(), 1u);
  expect_mentions(cache_only.warnings[0], {"--cache", "no effect", "--algorithm object"});
  const Options exchange = parse_ok({"--algorithm", "image", "--exchange", "alltoallv"});
  ASSERT_EQ(exchange.warnings.size(), 1u);
  expect_mentions(exchange.warnings[0], {"--exchange", "no effect", "--algorithm image"});
}

TEST(ParseOptionsErrors, Algorithm) {
  expect_mentions(error_of({"--algorithm", "hybrid"}),
                  {"--algorithm", "hybrid", "object or image"});
  for (const char* bad : {"-1", "1e6", "12kB", "", "18446744073709551616"}) {
    expect_mentions(error_of({"--algorithm", "image", "--cache", bad}),
                    {"--cache", "whole number of bytes"});
  }
  expect_mentions(error_of({"--algorithm", "image", "--composite", "binary-swap"}),
                  {"--composite binary-swap", "--algorithm image", "--composite direct"});
  expect_mentions(error_of({"--algorithm", "image", "--redistribution-only"}),
                  {"--redistribution-only", "--algorithm image"});
  expect_mentions(error_of({"--algorithm", "image", "--adaptive", "on"}),
                  {"--adaptive on", "--algorithm image", "--adaptive off"});
  expect_mentions(error_of({"--algorithm", "image", "--dump-local", "somewhere"}),
                  {"--dump-local", "--algorithm image"});
}

// Text that is not a number is refused with the range the option accepts, not the library's
// "Could not convert", and control bytes in it are shown escaped.
TEST(ParseOptionsErrors, NumbersThatAreNotNumbers) {
  EXPECT_EQ(error_of({"--threads", "nan"}),
            "--threads nan is not a whole number: give 1 to 256 threads");
  EXPECT_EQ(error_of({"--frames", "1e3"}),
            "--frames 1e3 is not a whole number: give at least 1 frame");
  for (const char* bad : {"abc", "", "1.5", "99999999999999999999"}) {
    expect_mentions(error_of({"--threads", bad}),
                    {"--threads", "is not a whole number", "1 to 256"});
  }
  EXPECT_EQ(error_of({"--step", "\x1b[2J"}),
            "--step \\x1b[2J is not a number: give a step in [0.01, 8] voxels");
  // A value that parses is shown as given, not as the float it became.
  EXPECT_EQ(error_of({"--step", "1e-40"}),
            "--step 1e-40 is out of range: give a step in [0.01, 8] voxels");
}

TEST(ParseOptions, VirtualDelta) {
  const Options o =
      parse_ok({"--mesh", "4x8", "--topology", "torus", "--link-mbps", "50", "--hop-latency-us",
                "0.5", "--message-overhead-us", "10", "--network-time", "routed",
                "--node-channel-mbps", "12.5", "--receive-overhead-us", "20"});
  EXPECT_EQ(o.mesh_text, "4x8");
  EXPECT_EQ(o.topology, Topology::Torus);
  EXPECT_DOUBLE_EQ(o.machine.link_bytes_per_s, 50e6);
  EXPECT_DOUBLE_EQ(o.machine.hop_latency_s, 0.5e-6);
  EXPECT_DOUBLE_EQ(o.machine.message_overhead_s, 10e-6);
  EXPECT_DOUBLE_EQ(o.machine.node_channel_bytes_per_s, 12.5e6);
  EXPECT_DOUBLE_EQ(o.machine.receive_overhead_s, 20e-6);
  EXPECT_EQ(o.network_time, NetworkTime::Routed);
  EXPECT_EQ(parse_ok({"--topology", "mesh3d"}).topology, Topology::Mesh3d);
  EXPECT_EQ(parse_ok({"--network-time", "measured"}).network_time, NetworkTime::Measured);
}

TEST(ParseOptions, NodeModel) {
  const Options host = parse_ok({});
  EXPECT_TRUE(host.node.measured);  // DESIGN: today's behaviour by default
  EXPECT_EQ(host.node.name, "host");
  const Options i860 = parse_ok({"--node", "i860"});
  EXPECT_FALSE(i860.node.measured);
  EXPECT_EQ(i860.node.name, "i860");
  EXPECT_EQ(i860.node.costs.shading_s, i860_costs().shading_s);
  const TempDir dir;
  const std::string file = dir.write(
      "node.json",
      R"({"frame_s": 0, "ray_s": 1, "sample_s": 2, "shading_s": 3, "interpolated_s": 4, "over_s": 5,)"
      R"( "pack_s": 6, "unpack_s": 7})");
  const Options own = parse_ok({"--node", file});
  EXPECT_FALSE(own.node.measured);
  EXPECT_EQ(own.node.name, file);
  EXPECT_EQ(own.node.costs.unpack_s, 7.0);
}

TEST(ParseOptionsErrors, NodeModel) {
  expect_mentions(error_of({"--node", "i960"}), {"--node", "i960", "host, i860"});
  const TempDir dir;
  const std::string negative = dir.write(
      "neg.json",
      R"({"frame_s": 0, "ray_s": 1, "sample_s": -2, "shading_s": 3, "interpolated_s": 4, "over_s": 5,)"
      R"( "pack_s": 6, "unpack_s": 7})");
  expect_mentions(error_of({"--node", negative}), {"--node", negative, "sample_s", ">= 0"});
  const std::string unknown = dir.write("unknown.json", R"({"mips": 40})");
  expect_mentions(error_of({"--node", unknown}), {"--node", unknown, "mips", "not a known key"});
  const std::string absent = dir.file("absent.json");
  expect_mentions(error_of({"--node", absent}), {"--node", absent, "not host, i860"});
  const std::string folder = dir.file("");
  expect_mentions(error_of({"--node", folder}), {"--node", "folder", "i860"});
  expect_mentions(error_of({"--node", ""}), {"--node", "i860"});
}

TEST(ParseOptions, Output) {
  const Options o = parse_ok({"--output", "o/%04d.exr", "--frames", "3", "--png", "p/f.png",
                              "--exr-type", "float", "--report", "x.csv", "--quiet"});
  EXPECT_EQ(o.output, "o/%04d.exr");
  EXPECT_EQ(o.png, "p/f.png");
  EXPECT_EQ(o.exr_type, ExrPixelType::Float);
  EXPECT_EQ(o.report_path, "x.csv");
  EXPECT_EQ(o.report_format, ReportFormat::Csv);
  EXPECT_TRUE(o.quiet);
  EXPECT_EQ(parse_ok({"--report", "dir.v2/x.json"}).report_format, ReportFormat::Json);
  EXPECT_EQ(parse_ok({"--exr-type", "half"}).exr_type, ExrPixelType::Half);
  // --no-output makes an empty --output acceptable.
  EXPECT_TRUE(parse_ok({"--no-output", "--output", ""}).no_output);
}

TEST(ParseOptions, HelpListsEveryOption) {
  for (const char* flag : {"--help", "-h"}) {
    const ParseResult r = parse({flag});
    EXPECT_TRUE(r.exit_now);
    for (const char* option : {"--volume",
                               "--sources",
                               "--blocks",
                               "--image",
                               "--eye",
                               "--look-at",
                               "--up",
                               "--fovy",
                               "--ortho",
                               "--frames",
                               "--orbit",
                               "--mode",
                               "--iso",
                               "--surface-colour",
                               "--surface-opacity",
                               "--ambient",
                               "--diffuse",
                               "--specular",
                               "--shininess",
                               "--shade",
                               "--tf",
                               "--opacity-unit",
                               "--step",
                               "--art",
                               "--region",
                               "--assign",
                               "--seed",
                               "--exchange",
                               "--redistribution-only",
                               "--algorithm",
                               "--cache",
                               "--mesh",
                               "--topology",
                               "--link-mbps",
                               "--hop-latency-us",
                               "--message-overhead-us",
                               "--node-channel-mbps",
                               "--receive-overhead-us",
                               "--network-time",
                               "--output",
                               "--no-output",
                               "--png",
                               "--exr-type",
                               "--report",
                               "--quiet",
                               "--version",
                               "--help"}) {
      EXPECT_NE(r.message.find(option), std::string::npos) << option << " missing from --help";
    }
  }
  // --help wins even over a bad value elsewhere on the line, before or after it.
  EXPECT_TRUE(parse({"--help", "--region", "0"}).exit_now);
  EXPECT_TRUE(parse({"--threads", "0", "--help"}).exit_now);
  EXPECT_TRUE(parse({"--mode", "mip", "-h"}).exit_now);
}

TEST(ParseOptions, Version) {
  const ParseResult r = parse({"--version"});
  EXPECT_TRUE(r.exit_now);
  EXPECT_EQ(r.message, "deltacast " DELTACAST_VERSION);
  EXPECT_NE(std::string(DELTACAST_VERSION), "");
  const ParseResult over_bad_value = parse({"--step", "9", "--version"});
  EXPECT_TRUE(over_bad_value.exit_now);
  EXPECT_EQ(over_bad_value.message, "deltacast " DELTACAST_VERSION);
}

TEST(ParseOptionsErrors, UnknownOptionsAndMissingValues) {
  expect_mentions(error_of({"--bogus"}), {"--bogus"});
  expect_mentions(error_of({"--region"}), {"--region"});
  expect_mentions(error_of({"--region", "abc"}), {"--region", "abc"});
  expect_mentions(error_of({"--frames", "2.5"}), {"--frames", "2.5"});
  expect_mentions(error_of({"stray"}), {"stray"});
}

TEST(ParseOptionsErrors, Vectors) {
  expect_mentions(error_of({"--eye", "1,2"}), {"--eye", "1,2"});
  expect_mentions(error_of({"--eye", "1,2,x"}), {"--eye", "1,2,x"});
  // Past float's range or not finite: the line says what range is accepted.
  for (const char* bad : {"1e39,0,0", "nan,0,0", "0,inf,0"}) {
    expect_mentions(error_of({"--eye", bad}), {"--eye", bad, "three finite numbers", "3.4e38"});
  }
  expect_mentions(error_of({"--eye", "1,2,3,4"}), {"--eye", "1,2,3,4"});
  expect_mentions(error_of({"--look-at", "a,b,c"}), {"--look-at", "a,b,c"});
  expect_mentions(error_of({"--up", "1,,2"}), {"--up", "1,,2"});
  expect_mentions(error_of({"--up", "0,1,0,"}), {"--up", "0,1,0,"});
  expect_mentions(error_of({"--blocks", "2,2"}), {"--blocks", "2,2"});
  expect_mentions(error_of({"--blocks", "2.5,1,1"}), {"--blocks", "2.5,1,1"});
  expect_mentions(error_of({"--blocks", "2;2;2"}), {"--blocks", "2;2;2"});
  expect_mentions(error_of({"--surface-colour", "0,0"}), {"--surface-colour", "0,0"});
}

TEST(ParseOptionsErrors, Volume) {
  expect_mentions(error_of({"--volume", "cube"}), {"--volume", "cube"});
  expect_mentions(error_of({"--volume", "gaussian:0"}), {"--volume", "gaussian:0"});
  expect_mentions(error_of({"--volume", "gaussian:4x4"}), {"--volume", "gaussian:4x4"});
}

TEST(ParseOptionsErrors, ImageAndRegion) {
  expect_mentions(error_of({"--image", "0x10"}), {"--image", "0x10"});
  expect_mentions(error_of({"--image", "0x0"}), {"--image", "0x0"});
  expect_mentions(error_of({"--image", "10x-1"}), {"--image", "10x-1"});
  expect_mentions(error_of({"--image", "40000x10"}), {"--image", "40000x10"});
  expect_mentions(error_of({"--image", "256"}), {"--image", "256"});
  expect_mentions(error_of({"--image", "256x256x3"}), {"--image", "256x256x3"});
  expect_mentions(error_of({"--region", "0"}), {"--region", "0"});
  expect_mentions(error_of({"--region", "-4"}), {"--region", "-4"});
  expect_mentions(error_of({"--region", "automatic"}), {"--region", "automatic", "auto"});
  expect_mentions(error_of({"--region", "1000"}), {"--region", "1000", "256x256"});
  expect_mentions(error_of({"--image", "64x32", "--region", "65"}), {"--region", "65", "64x32"});
}

TEST(ParseOptionsErrors, Camera) {
  expect_mentions(error_of({"--fovy", "0"}), {"--fovy", "0"});
  expect_mentions(error_of({"--fovy", "180"}), {"--fovy", "180"});
  expect_mentions(error_of({"--fovy", "-10"}), {"--fovy", "-10"});
  expect_mentions(error_of({"--ortho", "0"}), {"--ortho", "0"});
  expect_mentions(error_of({"--ortho", "-1"}), {"--ortho", "-1"});
  expect_mentions(error_of({"--frames", "0"}), {"--frames", "0"});
  expect_mentions(error_of({"--eye", "0.5,0.5,0.5", "--look-at", "0.5,0.5,0.5"}),
                  {"--eye", "--look-at", "0.5,0.5,0.5"});
  // The default look-at is the volume's centre, here (0.5, 0.5, 0.5).
  expect_mentions(error_of({"--eye", "0.5,0.5,0.5"}), {"--eye", "0.5,0.5,0.5"});
  expect_mentions(error_of({"--eye", "0.5,0.5,3", "--up", "0,0,1"}), {"--up", "0,0,1"});
  expect_mentions(error_of({"--eye", "0.5,0.5,3", "--up", "0,0,-2"}), {"--up", "0,0,-2"});
  expect_mentions(error_of({"--up", "0,0,0"}), {"--up", "0,0,0"});
}

TEST(ParseOptionsErrors, Rendering) {
  expect_mentions(error_of({"--mode", "foo"}), {"--mode", "foo", "iso", "dvr"});
  expect_mentions(error_of({"--step", "0"}), {"--step", "0"});
  expect_mentions(error_of({"--step", "0.001"}), {"--step", "0.001"});
  expect_mentions(error_of({"--step", "9"}), {"--step", "9"});
  expect_mentions(error_of({"--art", "0"}), {"--art", "0"});
  expect_mentions(error_of({"--art", "1.5"}), {"--art", "1.5"});
  expect_mentions(error_of({"--art", "2"}), {"--art", "2"});
  expect_mentions(error_of({"--art", "-0.5"}), {"--art", "-0.5"});
  expect_mentions(error_of({"--art", "x"}), {"--art", "x"});
  expect_mentions(error_of({"--iso", "nan"}), {"--iso", "nan"});
  expect_mentions(error_of({"--surface-colour", "1.5,0,0"}), {"--surface-colour", "1.5,0,0"});
  expect_mentions(error_of({"--surface-colour", "0,-0.1,0"}), {"--surface-colour", "0,-0.1,0"});
  expect_mentions(error_of({"--surface-opacity", "0"}), {"--surface-opacity", "0"});
  expect_mentions(error_of({"--surface-opacity", "1.5"}), {"--surface-opacity", "1.5"});
  expect_mentions(error_of({"--ambient", "2"}), {"--ambient", "2"});
  expect_mentions(error_of({"--diffuse", "-1"}), {"--diffuse", "-1"});
  expect_mentions(error_of({"--specular", "1.1"}), {"--specular", "1.1"});
  expect_mentions(error_of({"--shininess", "0.5"}), {"--shininess", "0.5"});
  expect_mentions(error_of({"--opacity-unit", "0"}), {"--opacity-unit", "0"});
  EXPECT_EQ(error_of({"--mode", "dvr", "--shade", "yes"}),
            "--shade 'yes' is not known: use on or off");
}

TEST(ParseOptionsErrors, Files) {
  const TempDir dir;
  const std::string missing_tf = dir.file("missing.tf");
  expect_mentions(error_of({"--tf", missing_tf}), {"--tf", missing_tf});
  const std::string short_line = dir.write("short.tf", "0 0 0 0 0\n1 1 1 1\n");
  expect_mentions(error_of({"--tf", short_line}), {"--tf", short_line, ":2"});
  const std::string decreasing = dir.write("decreasing.tf", "1 0 0 0 0\n0 1 1 1 1\n");
  expect_mentions(error_of({"--tf", decreasing}), {"--tf", decreasing});
  const std::string empty_tf = dir.write("empty.tf", "# nothing\n");
  expect_mentions(error_of({"--tf", empty_tf}), {"--tf", empty_tf});

  const std::string missing_json = dir.file("missing.json");
  expect_mentions(error_of({"--sources", missing_json}), {"--sources", missing_json});
  const std::string bad_json = dir.write("bad.json", "{\"points\": [");
  expect_mentions(error_of({"--sources", bad_json}), {"--sources", bad_json, "JSON"});
  const std::string no_sources = dir.write("none.json", "{\"points\": [], \"lines\": []}");
  expect_mentions(error_of({"--sources", no_sources}), {"--sources", no_sources});
}

TEST(ParseOptionsErrors, Choices) {
  expect_mentions(error_of({"--assign", "foo"}), {"--assign", "foo", "random"});
  expect_mentions(error_of({"--exchange", "foo"}), {"--exchange", "foo", "p2p"});
  expect_mentions(error_of({"--topology", "ring"}), {"--topology", "ring", "torus"});
  expect_mentions(error_of({"--exr-type", "double"}), {"--exr-type", "double", "half"});
  expect_mentions(error_of({"--network-time", "never"}), {"--network-time", "never", "routed"});
}

TEST(ParseOptionsErrors, Network) {
  expect_mentions(error_of({"--link-mbps", "0"}), {"--link-mbps", "0"});
  expect_mentions(error_of({"--link-mbps", "-5"}), {"--link-mbps", "-5"});
  expect_mentions(error_of({"--hop-latency-us", "-1"}), {"--hop-latency-us", "-1"});
  expect_mentions(error_of({"--message-overhead-us", "-1"}), {"--message-overhead-us", "-1"});
  expect_mentions(error_of({"--node-channel-mbps", "0"}), {"--node-channel-mbps", "0"});
  expect_mentions(error_of({"--receive-overhead-us", "-1"}), {"--receive-overhead-us", "-1"});
}

TEST(ParseOptionsErrors, Output) {
  expect_mentions(error_of({"--output", "f%s.exr"}), {"--output", "f%s.exr", "%d"});
  expect_mentions(error_of({"--output", "f%d%d.exr"}), {"--output", "f%d%d.exr"});
  expect_mentions(error_of({"--output", "f%d_%04d.exr"}), {"--output", "f%d_%04d.exr"});
  expect_mentions(error_of({"--output", "f%.exr"}), {"--output", "f%.exr"});
  expect_mentions(error_of({"--output", "f%"}), {"--output", "f%"});
  expect_mentions(error_of({"--output", "f%010d.exr"}), {"--output", "f%010d.exr"});
  expect_mentions(error_of({"--output", ""}), {"--output", "--no-output"});
  expect_mentions(error_of({"--png", "p%s.png"}), {"--png", "p%s.png"});
  expect_mentions(error_of({"--report", "foo.txt"}), {"--report", "foo.txt", ".json", ".csv"});
  expect_mentions(error_of({"--report", "report"}), {"--report", "report"});
  expect_mentions(error_of({"--report", "x.json.bak"}), {"--report", "x.json.bak"});
}

TEST(ValidateForRanks, AcceptsWorkableRuns) {
  for (int ranks : {1, 2, 3, 4, 7, 8, 16}) {
    EXPECT_NO_THROW(validate_for_ranks(parse_ok({"--volume", "gaussian:32"}), ranks)) << ranks;
  }
  EXPECT_NO_THROW(validate_for_ranks(parse_ok({"--blocks", "2,2,2"}), 8));
  EXPECT_NO_THROW(validate_for_ranks(parse_ok({"--blocks", "1,1,3"}), 3));
  EXPECT_NO_THROW(validate_for_ranks(parse_ok({"--mesh", "2x3"}), 6));
  EXPECT_NO_THROW(validate_for_ranks(parse_ok({"--mesh", "4x4"}), 6));  // spare nodes are fine
  EXPECT_NO_THROW(validate_for_ranks(parse_ok({"--topology", "mesh3d", "--mesh", "2x2x2"}), 8));
  // One rank per voxel is the limit, not past it.
  EXPECT_NO_THROW(
      validate_for_ranks(parse_ok({"--volume", "gaussian:1x1x2", "--blocks", "1,1,2"}), 2));
}

TEST(ValidateForRanks, RefusesImpossibleDecompositions) {
  expect_mentions(validate_error({"--blocks", "3,1,1"}, 4), {"--blocks", "3,1,1", "4"});
  expect_mentions(validate_error({"--blocks", "2,2,2"}, 4), {"--blocks", "2,2,2", "4"});
  expect_mentions(validate_error({"--blocks", "0,1,4"}, 4), {"--blocks", "0,1,4"});
  expect_mentions(validate_error({"--blocks", "-1,-1,4"}, 4), {"--blocks", "-1,-1,4"});
  expect_mentions(validate_error({"--volume", "gaussian:1x1x2"}, 3),
                  {"3 ranks", "2 voxels", "gaussian:1x1x2"});
  expect_mentions(validate_error({"--volume", "gaussian:1x1x2"}, 4), {"4 ranks", "gaussian:1x1x2"});
  // Enough voxels in all, but not along the axis the blocks cut.
  expect_mentions(validate_error({"--volume", "gaussian:1x4x4", "--blocks", "2,1,1"}, 2),
                  {"--blocks", "2,1,1", "x"});
  // The same from the default decomposition, which the user did not write: 7 ranks fit the 8
  // voxels of a 2x2x2 volume in number, but 7 blocks fit along no axis.
  expect_mentions(validate_error({"--volume", "gaussian:2x2x2"}, 7),
                  {"--volume", "gaussian:2x2x2", "--blocks", "7 ranks"});
  // The default decomposition follows the volume's shape: 4 ranks cut a 1x1x4 volume along z.
  EXPECT_NO_THROW(validate_for_ranks(parse_ok({"--volume", "gaussian:1x1x4"}), 4));
}

TEST(ValidateForRanks, RefusesMeshesThatCannotHoldTheRanks) {
  expect_mentions(validate_error({"--mesh", "1x2"}, 4), {"--mesh", "1x2", "4"});
  expect_mentions(validate_error({"--mesh", "2x2"}, 5), {"--mesh", "2x2", "5"});
  expect_mentions(validate_error({"--mesh", "4"}, 4), {"--mesh", "4"});
  expect_mentions(validate_error({"--mesh", "2x0"}, 1), {"--mesh", "2x0"});
  expect_mentions(validate_error({"--mesh", "axb"}, 1), {"--mesh", "axb"});
  expect_mentions(validate_error({"--topology", "mesh3d", "--mesh", "2x2"}, 4),
                  {"--mesh", "2x2", "mesh3d"});
  expect_mentions(validate_error({"--topology", "mesh3d", "--mesh", "1x2x1"}, 4),
                  {"--mesh", "1x2x1", "4"});
}

TEST(FramePath, PlainPaths) {
  EXPECT_EQ(frame_path("out/frame.exr", 0, 1), "out/frame.exr");
  EXPECT_EQ(frame_path("frame.exr", 0, 2), "frame.0000.exr");
  EXPECT_EQ(frame_path("out/frame.exr", 3, 10), "out/frame.0003.exr");
  EXPECT_EQ(frame_path("out/frame.exr", 12345, 20000), "out/frame.12345.exr");
  EXPECT_EQ(frame_path("out/frame", 2, 3), "out/frame.0002");
  EXPECT_EQ(frame_path("out.d/frame", 1, 2), "out.d/frame.0001");
  EXPECT_EQ(frame_path("out.d/frame.exr", 1, 2), "out.d/frame.0001.exr");
  EXPECT_EQ(frame_path("a.b/c.d/f.tar.exr", 4, 5), "a.b/c.d/f.tar.0004.exr");
}

TEST(FramePath, Patterns) {
  EXPECT_EQ(frame_path("f%d.exr", 12, 20), "f12.exr");
  EXPECT_EQ(frame_path("f%d.exr", 0, 1), "f0.exr");
  EXPECT_EQ(frame_path("f%04d.exr", 7, 20), "f0007.exr");
  EXPECT_EQ(frame_path("f%04d.exr", 12345, 20000), "f12345.exr");
  EXPECT_EQ(frame_path("%02d/frame.exr", 3, 4), "03/frame.exr");
  EXPECT_EQ(frame_path("out.d/%d", 9, 10), "out.d/9");
}

TEST(FramePath, BadPatterns) {
  for (const char* bad : {"f%s.exr", "f%d%d.exr", "f%04d%d.exr", "f%.exr", "f%", "f%5d.exr",
                          "f%010d.exr", "100%.exr", "f%d%%.exr"}) {
    try {
      (void)frame_path(bad, 0, 2);
      ADD_FAILURE() << bad << " accepted";
    } catch (const UserError& e) {
      expect_mentions(e.what(), {bad});
    }
  }
}

TEST(ParseOptionsErrors, MisspelledOptionNamesTheClosestOne) {
  EXPECT_EQ(error_of({"--frams", "3"}),
            "--frams is not an option: did you mean --frames? (see deltacast --help)");
  EXPECT_EQ(error_of({"--look-ta=0,0,0"}),
            "--look-ta is not an option: did you mean --look-at? (see deltacast --help)");
  EXPECT_EQ(error_of({"--ovewrite"}),
            "--ovewrite is not an option: did you mean --overwrite? (see deltacast --help)");
  // Nothing close: no guess.
  EXPECT_EQ(error_of({"--bogus"}), "--bogus is not an option (see deltacast --help)");
}

TEST(ParseOptions, ChoicesIgnoreCase) {
  EXPECT_EQ(parse_ok({"--mode", "DVR"}).render.mode, RenderMode::Dvr);
  EXPECT_EQ(parse_ok({"--mode", "Iso"}).render.mode, RenderMode::Iso);
  expect_mentions(error_of({"--mode", "MIP"}), {"--mode 'MIP'", "iso or dvr"});
  EXPECT_EQ(parse_ok({"--wire", "Half", "--topology", "TORUS", "--exr-type", "Float"}).wire_format,
            WirePixelFormat::Half);
}

TEST(ParseOptions, OptionsTheModeIgnoresGetOneWarning) {
  EXPECT_TRUE(parse_ok({"--mode", "dvr", "--tf", "mri"}).warnings.empty());
  EXPECT_TRUE(parse_ok({"--iso", "0.3"}).warnings.empty());
  const std::vector<std::string> iso = parse_ok({"--tf", "mri"}).warnings;
  ASSERT_EQ(iso.size(), 1u);
  EXPECT_EQ(iso[0], "--tf has no effect in iso mode (it applies to --mode dvr)");
  const std::vector<std::string> dvr =
      parse_ok({"--mode", "dvr", "--iso", "0.3", "--shininess", "20"}).warnings;
  ASSERT_EQ(dvr.size(), 1u);
  EXPECT_EQ(dvr[0],
            "--iso, --shininess have no effect in dvr mode (they apply to --mode iso; --shininess "
            "also to --shade on)");
  // Shaded dvr uses the lighting weights; iso has no use for --shade.
  EXPECT_TRUE(parse_ok({"--mode", "dvr", "--shade", "on", "--shininess", "20", "--ambient", "0.3"})
                  .warnings.empty());
  const std::vector<std::string> shaded =
      parse_ok({"--mode", "dvr", "--shade", "on", "--iso", "0.3", "--diffuse", "0.5"}).warnings;
  ASSERT_EQ(shaded.size(), 1u);
  EXPECT_EQ(shaded[0], "--iso has no effect in dvr mode (it applies to --mode iso)");
  const std::vector<std::string> iso_shade = parse_ok({"--shade", "on"}).warnings;
  ASSERT_EQ(iso_shade.size(), 1u);
  EXPECT_EQ(iso_shade[0], "--shade has no effect in iso mode (it applies to --mode dvr)");
  EXPECT_TRUE(parse_ok({"--redistribution-only", "--tf", "mri"}).warnings.empty());
}

TEST(ParseOptionsErrors, OutputNamesOfTheWrongKind) {
  EXPECT_EQ(error_of({"--png", "out/p.exr"}),
            "--png out/p.exr does not end in .png: give a PNG file name");
  EXPECT_EQ(error_of({"--output", "out/frame.png"}),
            "--output out/frame.png does not end in .exr: give an EXR file name");
  EXPECT_EQ(parse_ok({"--no-output", "--output", "x.txt"}).no_output, true);
}

TEST(ValidateForRanks, OneRankIsSingular) {
  EXPECT_EQ(validate_error({"--blocks", "2,1,1"}, 1),
            "--blocks 2,1,1 makes more than 1 block but there is 1 rank: give three positive "
            "counts whose product is 1");
  expect_mentions(validate_error({"--blocks", "1,1,1"}, 2),
                  {"makes 1 block but there are 2 ranks"});
}

// Every option sits in one of the help's sections (none left in CLI11's catch-all "Options").
TEST(ParseOptions, HelpHasSectionsAndExamples) {
  const ParseResult r = parse({"--help"});
  ASSERT_TRUE(r.exit_now);
  for (const char* section : {"\nData:\n", "\nCamera:\n", "\nRendering:\n", "\nCompositing:\n",
                              "\nNetwork and timing:\n", "\nOutput:\n", "\nExamples:\n"}) {
    EXPECT_NE(r.message.find(section), std::string::npos) << section << " missing";
  }
  EXPECT_EQ(r.message.find("\nOptions:\n"), std::string::npos) << r.message;
}

}  // namespace
}  // namespace deltacast
