// Error handling shared by every deltacast target.
//
// Two kinds of failure:
//  - UserError: something a user caused (a bad option, a bad file, an impossible decomposition).
//    Its what() is one line naming the bad value and what would be accepted. main() prints it once
//    (rank 0) and every rank exits non-zero.
//  - A broken invariant: DELTACAST_CHECK* throw InternalError with both values and the location.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace deltacast {

class UserError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

namespace detail {
[[noreturn]] inline void check_failed(const char* file, int line, const std::string& what) {
  std::ostringstream s;
  s << file << ":" << line << ": check failed: " << what;
  throw InternalError(s.str());
}

template <class A, class B>
[[noreturn]] void check_op_failed(const char* file, int line, const char* expr, const A& a,
                                  const B& b) {
  std::ostringstream s;
  s << expr << " (" << a << " vs " << b << ")";
  check_failed(file, line, s.str());
}
}  // namespace detail

}  // namespace deltacast

#define DELTACAST_CHECK(cond)                                                  \
  do {                                                                         \
    if (!(cond)) ::deltacast::detail::check_failed(__FILE__, __LINE__, #cond); \
  } while (false)

#define DELTACAST_CHECK_OP(a, op, b)                                                             \
  do {                                                                                           \
    const auto& dc_a_ = (a);                                                                     \
    const auto& dc_b_ = (b);                                                                     \
    if (!(dc_a_ op dc_b_))                                                                       \
      ::deltacast::detail::check_op_failed(__FILE__, __LINE__, #a " " #op " " #b, dc_a_, dc_b_); \
  } while (false)

#define DELTACAST_CHECK_EQ(a, b) DELTACAST_CHECK_OP(a, ==, b)
#define DELTACAST_CHECK_NE(a, b) DELTACAST_CHECK_OP(a, !=, b)
#define DELTACAST_CHECK_LT(a, b) DELTACAST_CHECK_OP(a, <, b)
#define DELTACAST_CHECK_LE(a, b) DELTACAST_CHECK_OP(a, <=, b)
#define DELTACAST_CHECK_GE(a, b) DELTACAST_CHECK_OP(a, >=, b)
