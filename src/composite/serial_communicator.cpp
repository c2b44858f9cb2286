#include "deltacast/serial_communicator.h"

#include <algorithm>

#include "deltacast/check.h"

namespace deltacast {

std::vector<std::byte> SerialCommunicator::do_allgather(std::span<const std::byte> record) {
  return {record.begin(), record.end()};
}

std::vector<std::byte> SerialCommunicator::do_gatherv(std::span<const std::byte> mine,
                                                      std::span<const std::size_t>, int) {
  return {mine.begin(), mine.end()};
}

std::vector<std::byte> SerialCommunicator::do_alltoallv(std::span<const std::byte> send,
                                                        std::span<const std::size_t> send_counts,
                                                        std::span<const std::size_t> recv_counts) {
  DELTACAST_CHECK_EQ(send_counts[0], recv_counts[0]);
  return {send.begin(), send.end()};
}

std::vector<std::vector<std::byte>> SerialCommunicator::do_exchange(
    std::span<const SendBuffer> sends, std::span<const ReceiveSpec> receives) {
  // Rank 0 can only talk to itself: the i-th receive takes the i-th send, as MPI would match them.
  DELTACAST_CHECK_EQ(sends.size(), receives.size());
  std::vector<std::vector<std::byte>> received;
  received.reserve(receives.size());
  for (std::size_t i = 0; i < sends.size(); ++i) {
    DELTACAST_CHECK_EQ(sends[i].dest, 0);
    if (receives[i].at_most) {
      DELTACAST_CHECK_LE(sends[i].bytes.size(), receives[i].bytes);
    } else {
      DELTACAST_CHECK_EQ(sends[i].bytes.size(), receives[i].bytes);
    }
    received.emplace_back(sends[i].bytes.begin(), sends[i].bytes.end());
  }
  return received;
}

}  // namespace deltacast
