#include "deltacast/collective.h"

#include <cstdint>

namespace deltacast {

void agree_on_error(Communicator& comm, std::string message) {
  const bool ok = message.empty();
  if (comm.all_agree(ok)) return;
  const auto first = static_cast<int>(
      comm.allreduce(static_cast<std::uint64_t>(ok ? comm.size() : comm.rank()), ReduceOp::Min));
  std::uint64_t length = comm.rank() == first ? message.size() : 0;
  length = comm.allreduce(length, ReduceOp::Max);
  message.resize(length);
  comm.broadcast(std::as_writable_bytes(std::span<char>(message.data(), message.size())), first);
  throw AgreedUserError(message);
}

}  // namespace deltacast
