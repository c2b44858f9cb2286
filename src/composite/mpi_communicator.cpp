// The only deltacast library file that includes mpi.h.
#include "deltacast/mpi_communicator.h"

#include <mpi.h>

#include <algorithm>
#include <climits>
#include <cstdlib>
#include <numeric>
#include <string>

#include "deltacast/check.h"

namespace deltacast {
namespace {

// Every MPI return code passes through here.
void mpi_check(int code, const char* call) {
  if (code == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING] = {};
  int length = 0;
  if (MPI_Error_string(code, text, &length) != MPI_SUCCESS) length = 0;
  throw InternalError(std::string(call) +
                      " failed: " + std::string(text, static_cast<std::size_t>(length)));
}

int to_int(std::size_t n) {
  DELTACAST_CHECK_LE(n, static_cast<std::size_t>(INT_MAX));
  return static_cast<int>(n);
}

MPI_Op to_mpi(ReduceOp op) {
  switch (op) {
    case ReduceOp::Sum:
      return MPI_SUM;
    case ReduceOp::Min:
      return MPI_MIN;
    case ReduceOp::Max:
      return MPI_MAX;
  }
  detail::check_failed(__FILE__, __LINE__, "unknown ReduceOp value");
}

// Counts and displacements of a v-collective, checked to fit MPI's int.
struct CountsDispls {
  std::vector<int> counts, displs;
};

CountsDispls counts_displs(std::span<const std::size_t> sizes) {
  CountsDispls c;
  std::size_t offset = 0;
  for (std::size_t n : sizes) {
    c.counts.push_back(to_int(n));
    c.displs.push_back(to_int(offset));
    offset += n;
  }
  to_int(offset);
  return c;
}

// MPI wants a valid address even for zero bytes on some implementations.
const std::byte* data_or_dummy(std::span<const std::byte> bytes) {
  static constexpr std::byte kDummy{};
  return bytes.empty() ? &kDummy : bytes.data();
}

std::byte* data_or_dummy(std::vector<std::byte>& bytes, std::byte& dummy) {
  return bytes.empty() ? &dummy : bytes.data();
}

constexpr int kExchangeTag = 7301;

class MpiCommunicator final : public Communicator {
 public:
  MpiCommunicator(MPI_Comm comm, int rank, int size) : Communicator(rank, size), comm_(comm) {}
  ~MpiCommunicator() override {
    int finalized = 0;
    if (MPI_Finalized(&finalized) == MPI_SUCCESS && !finalized) MPI_Comm_free(&comm_);
  }

  bool launcher_relays_output() const override {
    // Open MPI names each rank it starts in its environment (the MPI standard has no such call).
    return std::getenv("OMPI_COMM_WORLD_RANK") != nullptr;
  }

#if defined(DELTACAST_SMPI)
  // Under SMPI MPI_Wtime is the simulated clock. smpirun runs with
  // smpi/simulate-computation:no, so what the host computes costs no simulated time and the
  // node's time is injected instead: smpi_execute_benched runs `seconds` on this rank's
  // simulated host (at its own speed, whatever the platform says it is).
  double now() const override {
    return MPI_Wtime();
  }
  void simulate_compute(double seconds) override {
    DELTACAST_CHECK_GE(seconds, 0.0);
    if (seconds > 0.0) smpi_execute_benched(seconds);
  }
  bool clock_is_simulated() const override {
    return true;
  }
  void set_simulated_receive_overhead(double seconds) override {
    DELTACAST_CHECK_GE(seconds, 0.0);
    receive_overhead_s_ = seconds;
  }
#endif

 protected:
  void do_barrier() override {
    mpi_check(MPI_Barrier(comm_), "MPI_Barrier");
  }

  void do_allreduce(std::span<double> values, ReduceOp op) override {
    mpi_check(MPI_Allreduce(MPI_IN_PLACE, values.data(), to_int(values.size()), MPI_DOUBLE,
                            to_mpi(op), comm_),
              "MPI_Allreduce");
  }

  void do_allreduce(std::span<std::uint64_t> values, ReduceOp op) override {
    mpi_check(MPI_Allreduce(MPI_IN_PLACE, values.data(), to_int(values.size()), MPI_UINT64_T,
                            to_mpi(op), comm_),
              "MPI_Allreduce");
  }

  std::vector<std::byte> do_allgather(std::span<const std::byte> record) override {
    std::vector<std::byte> all(record.size() * static_cast<std::size_t>(size()));
    std::byte dummy{};
    const int n = to_int(record.size());
    mpi_check(MPI_Allgather(data_or_dummy(record), n, MPI_BYTE, data_or_dummy(all, dummy), n,
                            MPI_BYTE, comm_),
              "MPI_Allgather");
    return all;
  }

  std::vector<std::byte> do_gatherv(std::span<const std::byte> mine,
                                    std::span<const std::size_t> counts_at_root,
                                    int root) override {
    std::vector<std::byte> all;
    CountsDispls c;
    if (rank() == root) {
      c = counts_displs(counts_at_root);
      all.resize(static_cast<std::size_t>(c.displs.back()) +
                 static_cast<std::size_t>(c.counts.back()));
    }
    std::byte dummy{};
    mpi_check(
        MPI_Gatherv(data_or_dummy(mine), to_int(mine.size()), MPI_BYTE, data_or_dummy(all, dummy),
                    c.counts.data(), c.displs.data(), MPI_BYTE, root, comm_),
        "MPI_Gatherv");
    return all;
  }

  void do_broadcast(std::span<std::byte> bytes, int root) override {
    if (bytes.empty()) return;  // every rank passes the same size, so every rank returns here
    mpi_check(MPI_Bcast(bytes.data(), to_int(bytes.size()), MPI_BYTE, root, comm_), "MPI_Bcast");
  }

  std::vector<std::byte> do_alltoallv(std::span<const std::byte> send,
                                      std::span<const std::size_t> send_counts,
                                      std::span<const std::size_t> recv_counts) override {
    const CountsDispls s = counts_displs(send_counts);
    const CountsDispls r = counts_displs(recv_counts);
    std::vector<std::byte> received(static_cast<std::size_t>(r.displs.back()) +
                                    static_cast<std::size_t>(r.counts.back()));
    std::byte dummy{};
    mpi_check(MPI_Alltoallv(data_or_dummy(send), s.counts.data(), s.displs.data(), MPI_BYTE,
                            data_or_dummy(received, dummy), r.counts.data(), r.displs.data(),
                            MPI_BYTE, comm_),
              "MPI_Alltoallv");
    return received;
  }

  std::vector<std::vector<std::byte>> do_exchange(std::span<const SendBuffer> sends,
                                                  std::span<const ReceiveSpec> receives) override {
    std::vector<std::vector<std::byte>> received(receives.size());
    std::vector<MPI_Request> requests(receives.size() + sends.size(), MPI_REQUEST_NULL);
    std::vector<MPI_Status> statuses(requests.size());
    std::byte dummy{};
    for (std::size_t i = 0; i < receives.size(); ++i) {
      received[i].resize(receives[i].bytes);
      mpi_check(MPI_Irecv(data_or_dummy(received[i], dummy), to_int(receives[i].bytes), MPI_BYTE,
                          receives[i].source, kExchangeTag, comm_, &requests[i]),
                "MPI_Irecv");
    }
#if defined(DELTACAST_SMPI)
    simulated_sends(sends);
    simulated_receives(std::span(requests).first(receives.size()),
                       std::span(statuses).first(receives.size()));
#else
    for (std::size_t i = 0; i < sends.size(); ++i) {
      mpi_check(MPI_Isend(data_or_dummy(sends[i].bytes), to_int(sends[i].bytes.size()), MPI_BYTE,
                          sends[i].dest, kExchangeTag, comm_, &requests[receives.size() + i]),
                "MPI_Isend");
    }
    const int code = MPI_Waitall(to_int(requests.size()), requests.data(), statuses.data());
    if (code == MPI_ERR_IN_STATUS) {
      for (const MPI_Status& status : statuses) mpi_check(status.MPI_ERROR, "MPI_Waitall request");
    }
    mpi_check(code, "MPI_Waitall");
#endif
    for (std::size_t i = 0; i < receives.size(); ++i) {
      int count = 0;
      mpi_check(MPI_Get_count(&statuses[i], MPI_BYTE, &count), "MPI_Get_count");
      // A shorter message than announced means sender and receiver disagree on the fragments;
      // a sparse one (at_most) is as long as the sender made it.
      if (receives[i].at_most) {
        DELTACAST_CHECK_LE(count, to_int(receives[i].bytes));
        received[i].resize(static_cast<std::size_t>(count));
      } else {
        DELTACAST_CHECK_EQ(count, to_int(receives[i].bytes));
      }
    }
    return received;
  }

 private:
#if defined(DELTACAST_SMPI)
  // The simulated node's network interface sends one message at a time, as the Delta's did: each
  // send is synchronous (never buffered, so it holds this node until its last byte is delivered)
  // and the next starts after it. Messages go out by destination, starting after this rank and
  // wrapping round, so the ranks do not all queue at rank 0 first; messages to the same rank keep
  // their order. This also keeps at most one transfer per node in flight, which is what lets
  // SimGrid's bandwidth-sharing solver keep up with hundreds of nodes.
  void simulated_sends(std::span<const SendBuffer> sends) {
    const int n = size();
    const auto after_me = [&](int dest) { return (dest - rank() - 1 + n) % n; };
    std::vector<std::size_t> order(sends.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return after_me(sends[a].dest) < after_me(sends[b].dest);
    });
    for (std::size_t i : order) {
      MPI_Request request = MPI_REQUEST_NULL;
      mpi_check(MPI_Issend(data_or_dummy(sends[i].bytes), to_int(sends[i].bytes.size()), MPI_BYTE,
                           sends[i].dest, kExchangeTag, comm_, &request),
                "MPI_Issend");
      MPI_Status status;
      mpi_check(MPI_Wait(&request, &status), "MPI_Wait");
    }
  }

  // Each receive costs the node's processor receive_overhead_s_ as it completes (SMPI's own
  // receive overhead, smpi/or, applies only to buffered messages, which these are not).
  void simulated_receives(std::span<MPI_Request> requests, std::span<MPI_Status> statuses) {
    for (std::size_t done = 0; done < requests.size(); ++done) {
      int index = MPI_UNDEFINED;
      MPI_Status status;
      mpi_check(MPI_Waitany(to_int(requests.size()), requests.data(), &index, &status),
                "MPI_Waitany");
      DELTACAST_CHECK(index >= 0 && static_cast<std::size_t>(index) < requests.size());
      statuses[static_cast<std::size_t>(index)] = status;
      if (receive_overhead_s_ > 0.0) smpi_execute_benched(receive_overhead_s_);
    }
  }

  double receive_overhead_s_ = 0.0;
#endif
  MPI_Comm comm_;
};

}  // namespace

std::unique_ptr<Communicator> make_mpi_communicator() {
  MPI_Comm comm = MPI_COMM_NULL;
  mpi_check(MPI_Comm_dup(MPI_COMM_WORLD, &comm), "MPI_Comm_dup");
  mpi_check(MPI_Comm_set_errhandler(comm, MPI_ERRORS_RETURN), "MPI_Comm_set_errhandler");
  int rank = 0, size = 0;
  mpi_check(MPI_Comm_rank(comm, &rank), "MPI_Comm_rank");
  mpi_check(MPI_Comm_size(comm, &size), "MPI_Comm_size");
  return std::make_unique<MpiCommunicator>(comm, rank, size);
}

}  // namespace deltacast
