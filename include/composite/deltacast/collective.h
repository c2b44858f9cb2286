// What the ranks do together above the communicator's byte interface: agree on a user error, and
// gather same-sized records of a trivially copyable type to the root.
//
// Every function here is collective over `comm` (every rank calls it, in the same order).
#pragma once

#include <cstdint>
#include <cstring>
#include <exception>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "deltacast/check.h"
#include "deltacast/communicator.h"

namespace deltacast {

// The rank that assembles frames, writes the outputs and speaks for the run.
inline constexpr int kRoot = 0;

// A user error that every rank has agreed on, with the message to show: it is printed once, on
// the root, and every rank exits without aborting the job.
class AgreedUserError : public UserError {
 public:
  using UserError::UserError;
};

// A failure that is not a UserError (an exception from a library while an output is written; a
// full disk is a UserError and stays one) that every rank has agreed on: printed once, on the
// root, and every rank exits with status 3 through MPI_Finalize. Ending the job with MPI_Abort
// instead, while the other ranks wait in a later collective or in MPI_Finalize, leaves it to the
// launcher's teardown, and Open MPI's mpirun then now and then hangs or crashes in its own PMIx
// finalize after every rank is gone.
class AgreedRunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class ErrorKind : std::uint8_t { User, Run };

// Empty `message` on the ranks that succeeded. Returns when every rank passed an empty one;
// otherwise every rank throws, with the message and kind of the lowest failing rank,
// AgreedUserError (kind User) or AgreedRunError (kind Run).
void agree_on_error(Communicator& comm, std::string message, ErrorKind kind = ErrorKind::User);

// Runs `build` on every rank; if any rank threw a UserError, every rank throws AgreedUserError
// (agree_on_error), so that all leave together and one line is shown.
template <class F>
auto agreed(Communicator& comm, F&& build) {
  decltype(build()) value{};
  std::string message;
  try {
    value = build();
  } catch (const UserError& e) {
    message = e.what();
  }
  agree_on_error(comm, std::move(message));
  return value;
}

// Runs `work` on every rank (writing outputs, which the root alone may do); if any rank threw,
// every rank throws: AgreedUserError for a UserError, AgreedRunError for any other exception
// but std::bad_alloc, which main reports on its own.
template <class F>
void agreed_run(Communicator& comm, F&& work) {
  std::string message;
  ErrorKind kind = ErrorKind::User;
  try {
    work();
  } catch (const UserError& e) {
    message = e.what();
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) {
    message = e.what();
    kind = ErrorKind::Run;
  }
  // An exception without a message still has to fail the agreement.
  if (message.empty() && kind == ErrorKind::Run) message = "an output could not be written";
  agree_on_error(comm, std::move(message), kind);
}

// Every rank contributes `mine`, of the same length on every rank; returns comm.size() times that
// many values in rank order at `root`, an empty vector elsewhere.
template <class T>
std::vector<T> gather_to_root(Communicator& comm, std::span<const T> mine, int root) {
  static_assert(std::is_trivially_copyable_v<T>);
  const std::vector<std::size_t> sizes(static_cast<std::size_t>(comm.size()), mine.size_bytes());
  const std::vector<std::byte> bytes = comm.gatherv(std::as_bytes(mine), sizes, root);
  std::vector<T> all(bytes.size() / sizeof(T));
  // Empty away from the root, where data() may be null, which memcpy must not be given.
  if (!bytes.empty()) std::memcpy(all.data(), bytes.data(), bytes.size());
  return all;
}

}  // namespace deltacast
