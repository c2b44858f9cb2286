// The one interface through which deltacast talks to other ranks (STYLE.md: MPI behind one small
// interface). No MPI types appear here: the serial implementation (serial_communicator.h) lets
// everything above it run in one process, and the MPI one (mpi_communicator.h) is the only code
// that includes mpi.h.
//
// Every method except rank(), size(), now(), simulate_compute(), clock_is_simulated(), counters()
// and reset_counters() is collective over the communicator (every rank must call it, in the same
// order) unless it says otherwise; exchange() is collective in the sense that every rank must call
// it, each with its own set of peers.
//
// Traffic accounting happens here, in the non-virtual public methods, so every implementation
// counts the same way. Counts are logical payload: for each destination rank, the bytes of this
// call's data that must reach that rank from this one, and one message per destination with a
// non-zero payload. Collectives are counted by that payload (allgather and allreduce: this rank's
// contribution to every other rank; gatherv: this rank's part to the root; broadcast: the root's
// data to every other rank), not by whatever tree or ring the MPI library uses internally.
// Payload addressed to this rank itself is not network traffic and is counted separately.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace deltacast {

enum class ReduceOp { Sum, Min, Max };

struct TrafficCounters {
  std::uint64_t bytes_sent = 0;     // to other ranks
  std::uint64_t messages_sent = 0;  // to other ranks, non-empty payloads only
  std::uint64_t bytes_to_self = 0;  // payload this rank addressed to itself
  std::uint64_t messages_to_self = 0;
  std::vector<std::uint64_t> bytes_to;  // per destination rank (size() entries), self included
};

// One buffer of exchange(): `bytes` go to rank `dest`. The span must stay valid during the call.
struct SendBuffer {
  int dest = 0;
  std::span<const std::byte> bytes;
};

// One expected message of exchange(): exactly `bytes` bytes from rank `source`, or with
// `at_most` any size up to `bytes` (a sparse message, whose size only the sender knows: the
// receive is posted with room for `bytes` and the buffer returned has the size that arrived, as
// MPI_Get_count gives it; no probe and no extra message).
struct ReceiveSpec {
  int source = 0;
  std::size_t bytes = 0;
  bool at_most = false;
};

class Communicator {
 public:
  virtual ~Communicator() = default;
  Communicator(const Communicator&) = delete;
  Communicator& operator=(const Communicator&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }

  // Seconds on this rank's clock, from an arbitrary origin: every phase of the frame is timed with
  // it. A steady real clock for MPI and the serial communicator; the simulated clock under
  // SimGrid's SMPI, where real time says nothing about the simulated machine.
  virtual double now() const;
  // Tells the clock that this rank computed for `seconds` (>= 0) of the emulated node's time.
  // Nothing for MPI and serial, whose clocks see the computation itself; under SMPI the simulated
  // clock advances by `seconds`, since the host's own computing time is not charged there.
  virtual void simulate_compute(double seconds);
  // True when now() is a simulated clock (SMPI): the network phases' times are then the
  // simulated machine's, and the host's real time cannot be used for anything (no threads).
  virtual bool clock_is_simulated() const { return false; }
  // The simulated time (>= 0) a node's processor spends on each message exchange() receives.
  // Nothing for MPI and serial, whose receives cost what they cost; under SMPI the receiver's
  // clock advances by `seconds` as each of them completes.
  virtual void set_simulated_receive_overhead(double seconds);
  // True when the launcher relays this rank's standard output (Open MPI's mpirun gives each rank a
  // pseudo-terminal of its own and forwards what is written there), so that whether the output
  // reaches a terminal is a question about the launcher's standard output, not the rank's.
  virtual bool launcher_relays_output() const { return false; }

  void barrier();

  // Element-wise reduction in place; every rank passes the same number of values.
  void allreduce(std::span<double> values, ReduceOp op);
  void allreduce(std::span<std::uint64_t> values, ReduceOp op);
  double allreduce(double value, ReduceOp op);
  std::uint64_t allreduce(std::uint64_t value, ReduceOp op);

  // Logical AND over ranks: true only if every rank passed true. Lets every rank leave together
  // when any of them found a user error.
  bool all_agree(bool ok);

  // Every rank contributes a record of the same size; returns size() records in rank order.
  std::vector<std::byte> allgather(std::span<const std::byte> record);

  // Rank r contributes `mine`; at the root, `counts_at_root[r]` must be exactly its size (the
  // receiver knows what to expect; a mismatch throws). Returns the parts concatenated in rank order
  // at the root, an empty vector elsewhere. `counts_at_root` is only read at the root.
  std::vector<std::byte> gatherv(std::span<const std::byte> mine,
                                 std::span<const std::size_t> counts_at_root, int root);

  // Copies the root's `bytes` into every rank's `bytes`; all ranks pass spans of the same size.
  void broadcast(std::span<std::byte> bytes, int root);

  // `send` holds the parts for ranks 0..size()-1 back to back, part d being send_counts[d] bytes.
  // recv_counts[s] is the size of the part rank s sends here, which the caller knows in advance.
  // Returns the received parts back to back in source rank order.
  std::vector<std::byte> alltoallv(std::span<const std::byte> send,
                                   std::span<const std::size_t> send_counts,
                                   std::span<const std::size_t> recv_counts);

  // Non-blocking point-to-point round: posts every receive and send, then waits for all. Each
  // ReceiveSpec must be matched by exactly one SendBuffer of that size (at most that size, with
  // at_most) on the source; several
  // messages between the same pair are matched in the order they are listed (MPI's
  // non-overtaking rule). Returns one buffer per ReceiveSpec, in the order given.
  std::vector<std::vector<std::byte>> exchange(std::span<const SendBuffer> sends,
                                               std::span<const ReceiveSpec> receives);

  const TrafficCounters& counters() const { return counters_; }
  void reset_counters();

 protected:
  Communicator(int rank, int size);

  virtual void do_barrier() = 0;
  virtual void do_allreduce(std::span<double> values, ReduceOp op) = 0;
  virtual void do_allreduce(std::span<std::uint64_t> values, ReduceOp op) = 0;
  virtual std::vector<std::byte> do_allgather(std::span<const std::byte> record) = 0;
  virtual std::vector<std::byte> do_gatherv(std::span<const std::byte> mine,
                                            std::span<const std::size_t> counts_at_root,
                                            int root) = 0;
  virtual void do_broadcast(std::span<std::byte> bytes, int root) = 0;
  virtual std::vector<std::byte> do_alltoallv(std::span<const std::byte> send,
                                              std::span<const std::size_t> send_counts,
                                              std::span<const std::size_t> recv_counts) = 0;
  virtual std::vector<std::vector<std::byte>> do_exchange(
      std::span<const SendBuffer> sends, std::span<const ReceiveSpec> receives) = 0;

 private:
  void count(int dest, std::uint64_t bytes);
  void count_to_all(std::uint64_t bytes);

  int rank_ = 0;
  int size_ = 1;
  TrafficCounters counters_;
};

}  // namespace deltacast
