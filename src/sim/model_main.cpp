// deltacast-model: the paper's redistribution model (eqs. 5-13) as a table, from deltacast's own
// network model (network_model.h), for plots of image against object partitions.
//
//   deltacast-model --n 8,64,512 --d 128,256 [--c MB/s] [--bytes-per-voxel B] [--bytes-per-pixel B]
//                   [--r R] [--h H] [--screen P]
//
// One CSV row per (n, d): d is a cube edge (d^3 samples); p = screen^2 pixels, or with
// --screen 0 the paper's convention p^(1/2) = 2 d^(1/3) (eqs. 11-13).
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "deltacast/check.h"
#include "deltacast/cli_options.h"
#include "deltacast/network_model.h"
#include "deltacast/quote.h"
#include "deltacast/text_fields.h"

namespace {

// "8,64,512": numbers >= 1 (text_fields.h's rules); throws UserError naming the option.
std::vector<double> parse_list(const std::string& text, const char* option) {
  std::vector<double> values;
  for (const std::string_view item : deltacast::detail::split(text, ',')) {
    const std::optional<double> v = deltacast::detail::parse_number(item);
    if (!v || !(*v >= 1.0) || !std::isfinite(*v)) {
      throw deltacast::UserError(std::string(option) + " " + deltacast::quote_input(text) +
                                 " is not a list of numbers >= 1: give them as 8,64,512");
    }
    values.push_back(*v);
  }
  return values;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace deltacast;
  CLI::App app{"deltacast-model: the paper's redistribution model (eqs. 5-13) as a CSV table"};
  std::vector<double> ns{8, 27, 64, 125, 216, 512}, ds{64, 128, 256, 512};
  double c_mbps = 25.0, bytes_per_voxel = 1.0, bytes_per_pixel = 4.0, r = 1.0, h = 0.0;
  int screen = 256;
  app.add_option_function<std::string>(
         "--n", [&ns](const std::string& text) { ns = parse_list(text, "--n"); }, "node counts")
      ->default_str("8,27,64,125,216,512");
  app.add_option_function<std::string>(
         "--d", [&ds](const std::string& text) { ds = parse_list(text, "--d"); },
         "data cube edges (d^3 samples)")
      ->default_str("64,128,256,512");
  const auto positive = [](double v) { return v > 0.0 && std::isfinite(v); };
  cli::add_checked_option(app, "--c", c_mbps, positive, "give a positive bandwidth",
                          "channel bandwidth in MB/s");
  cli::add_checked_option(app, "--bytes-per-voxel", bytes_per_voxel, positive,
                          "give a positive size", "bytes of one data sample");
  cli::add_checked_option(app, "--bytes-per-pixel", bytes_per_pixel, positive,
                          "give a positive size", "bytes of one local-image pixel");
  cli::add_checked_option(
      app, "--r", r, [](double v) { return v >= 1.0 && std::isfinite(v); }, "give 1 or more",
      "replication factor of the image partition (1..n)");
  cli::add_checked_option(
      app, "--h", h, [](double v) { return v >= 0.0 && v <= 1.0; }, "give a ratio in [0, 1]",
      "cache hit ratio of the image partition: r becomes max(r, n h)");
  cli::add_checked_option(
      app, "--screen", screen, [](int v) { return v >= 0; }, "give 0 or more pixels",
      "screen edge in pixels; 0: p^(1/2) = 2 d^(1/3)");
  try {
    if (const std::optional<std::string> help =
            cli::parse_command_line(app, argc, argv, "deltacast-model")) {
      std::cout << *help;
      return 0;
    }
    const double c = c_mbps * 1e6;
    std::printf(
        "n,d_edge,p_px,r,image_bytes_eq5,image_2d_s_eq6,image_3d_s_eq7,object_bytes_eq8,"
        "object_2d_s_eq9,object_3d_s_eq10,object_scaled_bytes_eq11,object_scaled_2d_s_eq12,"
        "object_scaled_3d_s_eq13,ratio_image_to_object_2d,d_over_n_cuberoot\n");
    for (double d_edge : ds) {
      for (double n : ns) {
        const double d = d_edge * d_edge * d_edge;
        const double rr = std::min(n, std::max(r, n * h));
        const double p = screen > 0 ? double(screen) * screen : 4.0 * std::cbrt(d) * std::cbrt(d);
        const double m5 = image_partition_bytes(d * bytes_per_voxel, rr, n);
        const double m8 = object_partition_bytes(p * bytes_per_pixel, n);
        const double t9 = object_partition_time_2d_s(p * bytes_per_pixel, n, c);
        const double t6 = image_partition_time_2d_s(m5, n, c);
        std::printf("%g,%g,%g,%g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n", n,
                    d_edge, p, rr, m5, t6, image_partition_time_3d_s(m5, n, c), m8, t9,
                    object_partition_time_3d_s(p * bytes_per_pixel, n, c),
                    object_partition_scaled_bytes(d, bytes_per_pixel, n),
                    object_partition_scaled_time_2d_s(d, bytes_per_pixel, n, c),
                    object_partition_scaled_time_3d_s(d, bytes_per_pixel, n, c),
                    t9 > 0.0 ? t6 / t9 : 0.0, std::cbrt(d / n));
      }
    }
  } catch (const UserError& e) {
    std::cerr << "deltacast-model: error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
