// The virtual Delta under mpirun: the traffic the report routes is the traffic the exchange sent,
// and --emulate-network holds each exchange at least as long as the routed prediction.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "deltacast/collective.h"
#include "deltacast/frame_loop.h"
#include "deltacast/network_model.h"
#include "deltacast/options.h"
#include "mpi_test_main.h"

namespace deltacast {
namespace {

Options options_of(std::vector<std::string> args) {
  std::vector<const char*> argv{"deltacast"};
  for (const std::string& a : args) argv.push_back(a.c_str());
  Options o = parse_options(static_cast<int>(argv.size()), argv.data()).options;
  open_inputs(o);
  return o;
}

class VirtualNetwork : public ::testing::TestWithParam<const char*> {};

TEST_P(VirtualNetwork, TheExchangeIsHeldForTheRoutedTimeOfWhatItSent) {
  Communicator& comm = mpi_test::world();
  // A slow network (1 MB/s) makes the predicted time long against this machine's exchange.
  const Options options =
      options_of({"--volume", "gaussian:32", "--image", "96x96", "--no-output", "--link-mbps", "1",
                  "--emulate-network", "--wire", GetParam()});
  FramePipeline pipeline(comm, options, resolve_run(options, comm));
  const FrameResult result = pipeline.render(Camera(pipeline.start_camera()));
  // The row a rank reports adds up to the bytes it says it sent.
  std::uint64_t row_sum = 0;
  for (std::size_t d = 0; d < result.bytes_to.size(); ++d) {
    if (static_cast<int>(d) != comm.rank()) row_sum += result.bytes_to[d];
  }
  EXPECT_EQ(row_sum, result.record.bytes_sent);
  const std::vector<std::uint64_t> traffic =
      gather_to_root(comm, std::span<const std::uint64_t>(result.bytes_to), kRoot);
  double predicted = 0.0;
  if (comm.rank() == kRoot) {
    predicted =
        predict_redistribution(pipeline.mesh(), traffic, comm.size(), options.machine).routed_s;
  }
  comm.broadcast(std::as_writable_bytes(std::span<double>(&predicted, 1)), kRoot);
  const double held = result.record.phase[static_cast<int>(Phase::Redistribute)].wall_s;
  EXPECT_GE(held, predicted) << "the exchange took " << held << " s, the routed prediction "
                             << predicted << " s";
  if (comm.rank() == kRoot) {
    std::printf("[%s] %d ranks: routed prediction %.3f ms, exchange held %.3f ms\n", GetParam(),
                comm.size(), 1e3 * predicted, 1e3 * held);
  }
}

INSTANTIATE_TEST_SUITE_P(Wire, VirtualNetwork, ::testing::Values("float32", "unorm8"));

}  // namespace
}  // namespace deltacast
