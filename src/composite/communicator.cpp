#include "deltacast/communicator.h"

#include <numeric>

#include "deltacast/check.h"
#include "deltacast/timers.h"

namespace deltacast {

Communicator::Communicator(int rank, int size) : rank_(rank), size_(size) {
  DELTACAST_CHECK_GE(size, 1);
  DELTACAST_CHECK(rank >= 0 && rank < size);
  counters_.bytes_to.assign(static_cast<std::size_t>(size), 0);
}

double Communicator::now() const {
  return wall_seconds();
}

void Communicator::simulate_compute(double seconds) {
  DELTACAST_CHECK_GE(seconds, 0.0);
}

void Communicator::set_simulated_receive_overhead(double seconds) {
  DELTACAST_CHECK_GE(seconds, 0.0);
}

void Communicator::count(int dest, std::uint64_t bytes) {
  DELTACAST_CHECK(dest >= 0 && dest < size_);
  if (bytes == 0) return;
  counters_.bytes_to[static_cast<std::size_t>(dest)] += bytes;
  if (dest == rank_) {
    counters_.bytes_to_self += bytes;
    ++counters_.messages_to_self;
  } else {
    counters_.bytes_sent += bytes;
    ++counters_.messages_sent;
  }
}

void Communicator::count_to_all(std::uint64_t bytes) {
  for (int dest = 0; dest < size_; ++dest) count(dest, bytes);
}

void Communicator::reset_counters() {
  counters_ = TrafficCounters{};
  counters_.bytes_to.assign(static_cast<std::size_t>(size_), 0);
}

void Communicator::barrier() {
  do_barrier();
}

void Communicator::allreduce(std::span<double> values, ReduceOp op) {
  count_to_all(values.size_bytes());
  do_allreduce(values, op);
}

void Communicator::allreduce(std::span<std::uint64_t> values, ReduceOp op) {
  count_to_all(values.size_bytes());
  do_allreduce(values, op);
}

double Communicator::allreduce(double value, ReduceOp op) {
  allreduce(std::span<double>(&value, 1), op);
  return value;
}

std::uint64_t Communicator::allreduce(std::uint64_t value, ReduceOp op) {
  allreduce(std::span<std::uint64_t>(&value, 1), op);
  return value;
}

bool Communicator::all_agree(bool ok) {
  return allreduce(std::uint64_t{ok ? 1u : 0u}, ReduceOp::Min) == 1;
}

std::vector<std::byte> Communicator::allgather(std::span<const std::byte> record) {
  count_to_all(record.size());
  std::vector<std::byte> all = do_allgather(record);
  DELTACAST_CHECK_EQ(all.size(), record.size() * static_cast<std::size_t>(size_));
  return all;
}

std::vector<std::byte> Communicator::gatherv(std::span<const std::byte> mine,
                                             std::span<const std::size_t> counts_at_root,
                                             int root) {
  DELTACAST_CHECK(root >= 0 && root < size_);
  std::size_t total = 0;
  if (rank_ == root) {
    DELTACAST_CHECK_EQ(counts_at_root.size(), static_cast<std::size_t>(size_));
    DELTACAST_CHECK_EQ(counts_at_root[static_cast<std::size_t>(root)], mine.size());
    total = std::accumulate(counts_at_root.begin(), counts_at_root.end(), std::size_t{0});
  }
  count(root, mine.size());
  std::vector<std::byte> all = do_gatherv(mine, counts_at_root, root);
  DELTACAST_CHECK_EQ(all.size(), total);
  return all;
}

void Communicator::broadcast(std::span<std::byte> bytes, int root) {
  DELTACAST_CHECK(root >= 0 && root < size_);
  if (rank_ == root) {
    for (int dest = 0; dest < size_; ++dest) {
      if (dest != root) count(dest, bytes.size());
    }
  }
  do_broadcast(bytes, root);
}

std::vector<std::byte> Communicator::alltoallv(std::span<const std::byte> send,
                                               std::span<const std::size_t> send_counts,
                                               std::span<const std::size_t> recv_counts) {
  DELTACAST_CHECK_EQ(send_counts.size(), static_cast<std::size_t>(size_));
  DELTACAST_CHECK_EQ(recv_counts.size(), static_cast<std::size_t>(size_));
  DELTACAST_CHECK_EQ(std::accumulate(send_counts.begin(), send_counts.end(), std::size_t{0}),
                     send.size());
  for (int dest = 0; dest < size_; ++dest) count(dest, send_counts[static_cast<std::size_t>(dest)]);
  std::vector<std::byte> received = do_alltoallv(send, send_counts, recv_counts);
  DELTACAST_CHECK_EQ(received.size(),
                     std::accumulate(recv_counts.begin(), recv_counts.end(), std::size_t{0}));
  return received;
}

std::vector<std::vector<std::byte>> Communicator::exchange(std::span<const SendBuffer> sends,
                                                           std::span<const ReceiveSpec> receives) {
  for (const SendBuffer& send : sends) count(send.dest, send.bytes.size());
  for (const ReceiveSpec& receive : receives) {
    DELTACAST_CHECK(receive.source >= 0 && receive.source < size_);
  }
  std::vector<std::vector<std::byte>> received = do_exchange(sends, receives);
  DELTACAST_CHECK_EQ(received.size(), receives.size());
  for (std::size_t i = 0; i < receives.size(); ++i) {
    if (receives[i].at_most) {
      DELTACAST_CHECK_LE(received[i].size(), receives[i].bytes);
    } else {
      DELTACAST_CHECK_EQ(received[i].size(), receives[i].bytes);
    }
  }
  return received;
}

}  // namespace deltacast
