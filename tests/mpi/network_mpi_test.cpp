// The virtual Delta under mpirun: the traffic the report routes is the traffic the exchange sent,
// and --emulate-network holds each exchange at least as long as the routed prediction.
#include <mpi.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "deltacast/frame_loop.h"
#include "deltacast/mpi_communicator.h"
#include "deltacast/network_model.h"
#include "deltacast/options.h"

namespace {

using namespace deltacast;

Options options_of(std::vector<std::string> args) {
  std::vector<const char*> argv{"deltacast"};
  for (const std::string& a : args) argv.push_back(a.c_str());
  return parse_options(static_cast<int>(argv.size()), argv.data()).options;
}

// The n x n traffic matrix at the root, from every rank's bytes_to row.
std::vector<std::uint64_t> gather_traffic(Communicator& comm,
                                          const std::vector<std::uint64_t>& row) {
  const auto n = static_cast<std::size_t>(comm.size());
  std::vector<std::size_t> sizes(n, n * sizeof(std::uint64_t));
  const auto bytes = comm.gatherv(std::as_bytes(std::span<const std::uint64_t>(row)), sizes, kRoot);
  std::vector<std::uint64_t> traffic(comm.rank() == kRoot ? n * n : 0);
  if (!traffic.empty()) std::memcpy(traffic.data(), bytes.data(), bytes.size());
  return traffic;
}

int run(Communicator& comm) {
  int failures = 0;
  const bool root = comm.rank() == kRoot;
  // A slow network (1 MB/s) makes the predicted time long against this machine's exchange.
  for (const char* wire : {"float32", "unorm8"}) {
    const Options options =
        options_of({"--volume", "gaussian:32", "--image", "96x96", "--no-output", "--link-mbps",
                    "1", "--emulate-network", "--wire", wire});
    FramePipeline pipeline(comm, options, resolve_run(options, comm));
    const FrameResult result = pipeline.render(Camera(pipeline.start_camera()));
    // The row a rank reports adds up to the bytes it says it sent.
    std::uint64_t row_sum = 0;
    for (std::size_t d = 0; d < result.bytes_to.size(); ++d) {
      if (static_cast<int>(d) != comm.rank()) row_sum += result.bytes_to[d];
    }
    if (row_sum != result.record.bytes_sent) {
      std::fprintf(stderr, "rank %d: row sums to %llu but %llu bytes were sent\n", comm.rank(),
                   static_cast<unsigned long long>(row_sum),
                   static_cast<unsigned long long>(result.record.bytes_sent));
      ++failures;
    }
    const std::vector<std::uint64_t> traffic = gather_traffic(comm, result.bytes_to);
    double predicted = 0.0;
    if (root) {
      predicted =
          predict_redistribution(pipeline.mesh(), traffic, comm.size(), options.machine).routed_s;
    }
    comm.broadcast(std::as_writable_bytes(std::span<double>(&predicted, 1)), kRoot);
    const double held = result.record.phase[static_cast<int>(Phase::Redistribute)].wall_s;
    const bool ok = held >= predicted;
    if (!ok) {
      std::fprintf(stderr, "rank %d (%s): exchange took %.6f s, prediction %.6f s\n", comm.rank(),
                   wire, held, predicted);
      ++failures;
    }
    if (root) {
      std::printf("[%s] %d ranks: routed prediction %.3f ms, exchange held %.3f ms: %s\n", wire,
                  comm.size(), 1e3 * predicted, 1e3 * held, ok ? "ok" : "FAILED");
    }
  }
  return failures;
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int failures = 0;
  {
    auto comm = make_mpi_communicator();
    try {
      failures = run(*comm);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "rank %d: %s\n", comm->rank(), e.what());
      failures = 1;
    }
    failures =
        static_cast<int>(comm->allreduce(static_cast<std::uint64_t>(failures), ReduceOp::Sum));
    if (comm->rank() == kRoot) {
      std::printf("%s: %d failure(s) over all ranks\n", failures ? "FAILED" : "passed", failures);
    }
  }
  MPI_Finalize();
  return failures == 0 ? 0 : 1;
}
