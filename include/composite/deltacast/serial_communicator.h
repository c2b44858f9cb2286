// A Communicator of one rank, for tests and single-process runs. Not thread-safe; owns no
// resources. Every collective is a copy; exchange() delivers messages addressed to rank 0 in order.
#pragma once

#include "deltacast/communicator.h"

namespace deltacast {

class SerialCommunicator final : public Communicator {
 public:
  SerialCommunicator() : Communicator(0, 1) {}

 protected:
  void do_barrier() override {}
  void do_allreduce(std::span<double>, ReduceOp) override {}
  void do_allreduce(std::span<std::uint64_t>, ReduceOp) override {}
  std::vector<std::byte> do_allgather(std::span<const std::byte> record) override;
  std::vector<std::byte> do_gatherv(std::span<const std::byte> mine,
                                    std::span<const std::size_t> counts_at_root, int root) override;
  void do_broadcast(std::span<std::byte>, int) override {}
  std::vector<std::byte> do_alltoallv(std::span<const std::byte> send,
                                      std::span<const std::size_t> send_counts,
                                      std::span<const std::size_t> recv_counts) override;
  std::vector<std::vector<std::byte>> do_exchange(std::span<const SendBuffer> sends,
                                                  std::span<const ReceiveSpec> receives) override;
};

}  // namespace deltacast
