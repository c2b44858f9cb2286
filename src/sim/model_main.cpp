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
#include <sstream>
#include <string>
#include <vector>

#include "deltacast/check.h"
#include "deltacast/network_model.h"

namespace {

std::vector<double> parse_list(const std::string& text, const char* option) {
  std::vector<double> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != item.size() || !(v >= 1.0) || !std::isfinite(v)) {
      throw deltacast::UserError(std::string(option) + " " + text +
                                 " is not a list of numbers >= 1: give them as 8,64,512");
    }
    values.push_back(v);
  }
  if (values.empty()) throw deltacast::UserError(std::string(option) + " is empty");
  return values;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace deltacast;
  CLI::App app{"deltacast-model: the paper's redistribution model (eqs. 5-13) as a CSV table"};
  std::string n_text = "8,27,64,125,216,512", d_text = "64,128,256,512";
  double c_mbps = 25.0, bytes_per_voxel = 1.0, bytes_per_pixel = 4.0, r = 1.0, h = 0.0;
  int screen = 256;
  app.add_option("--n", n_text, "node counts")->capture_default_str();
  app.add_option("--d", d_text, "data cube edges (d^3 samples)")->capture_default_str();
  app.add_option("--c", c_mbps, "channel bandwidth in MB/s")->capture_default_str();
  app.add_option("--bytes-per-voxel", bytes_per_voxel, "bytes of one data sample")
      ->capture_default_str();
  app.add_option("--bytes-per-pixel", bytes_per_pixel, "bytes of one local-image pixel")
      ->capture_default_str();
  app.add_option("--r", r, "replication factor of the image partition (1..n)")
      ->capture_default_str();
  app.add_option("--h", h, "cache hit ratio of the image partition: r becomes max(r, n h)")
      ->capture_default_str();
  app.add_option("--screen", screen, "screen edge in pixels; 0: p^(1/2) = 2 d^(1/3)")
      ->capture_default_str();
  try {
    app.parse(argc, argv);
    const auto ns = parse_list(n_text, "--n");
    const auto ds = parse_list(d_text, "--d");
    if (!(c_mbps > 0.0) || !(bytes_per_voxel > 0.0) || !(bytes_per_pixel > 0.0) || !(r >= 1.0) ||
        !(h >= 0.0 && h <= 1.0) || screen < 0) {
      throw UserError(
          "--c, --bytes-per-voxel, --bytes-per-pixel must be positive, --r >= 1, --h in [0, 1], "
          "--screen >= 0");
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
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    return 0;
  } catch (const CLI::ParseError& e) {
    std::cerr << "deltacast-model: error: " << e.what() << "\n";
    return 2;
  } catch (const UserError& e) {
    std::cerr << "deltacast-model: error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
