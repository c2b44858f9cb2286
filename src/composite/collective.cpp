#include "deltacast/collective.h"

#include <cstdint>

namespace deltacast {

void agree_on_error(Communicator& comm, std::string message, ErrorKind kind) {
  const bool ok = message.empty();
  if (comm.all_agree(ok)) return;
  const auto first = static_cast<int>(
      comm.allreduce(static_cast<std::uint64_t>(ok ? comm.size() : comm.rank()), ReduceOp::Min));
  // The first failing rank's kind travels as the payload's first byte.
  std::string payload;
  if (comm.rank() == first) payload = static_cast<char>(kind) + message;
  std::uint64_t length = payload.size();
  length = comm.allreduce(length, ReduceOp::Max);
  payload.resize(length);
  comm.broadcast(std::as_writable_bytes(std::span<char>(payload.data(), payload.size())), first);
  const std::string agreed_message = payload.substr(1);
  if (static_cast<ErrorKind>(payload[0]) == ErrorKind::Run) throw AgreedRunError(agreed_message);
  throw AgreedUserError(agreed_message);
}

}  // namespace deltacast
