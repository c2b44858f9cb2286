// Renders the paper's analytic volume as one block with deltacast::render, then prices an
// all-to-all exchange of its pixels among 8 nodes on the Delta's mesh with deltacast::mesh_map.
// Prints what it found and fails unless the image has content and the traffic was routed.
#include <cstdint>
#include <cstdio>
#include <vector>

#include "deltacast/camera.h"
#include "deltacast/gaussian_field.h"
#include "deltacast/mesh.h"
#include "deltacast/ray_caster.h"
#include "deltacast/routing.h"
#include "deltacast/voxel_block.h"

int main() {
  using namespace deltacast;
  const GridInfo grid = unit_cube_grid(glm::ivec3(32));
  const Box3i whole{glm::ivec3(0), grid.dims};
  const VoxelBlock voxels(grid, whole, sample_field(default_gaussian_field(), grid, whole));

  CameraSpec spec;
  spec.width_px = spec.height_px = 64;
  RenderSettings settings;
  settings.mode = RenderMode::Dvr;
  const Image image = render_block(Camera(spec), voxels, whole, settings);
  std::int64_t covered = 0;
  for (const Rgba& p : image.pixels()) covered += p.a > 0.0f ? 1 : 0;

  const int n = 8;
  const MeshShape mesh = near_square_mesh(n, Topology::Mesh);
  const std::uint64_t bytes = static_cast<std::uint64_t>(covered) * 16 / n;
  std::vector<std::uint64_t> traffic(static_cast<std::size_t>(n * n), bytes);
  const TrafficStats routed = route_traffic(mesh, traffic, n);

  std::printf("%lld of %lld pixels covered; %s, %llu messages, busiest link %llu bytes\n",
              static_cast<long long>(covered), static_cast<long long>(image.pixels().size()),
              to_string(mesh).c_str(), static_cast<unsigned long long>(routed.message_count),
              static_cast<unsigned long long>(routed.busiest_link_bytes));
  return covered > 0 && routed.message_count == 56 && routed.busiest_link_bytes > bytes ? 0 : 1;
}
