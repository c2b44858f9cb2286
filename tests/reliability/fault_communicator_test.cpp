#include "deltacast/fault_communicator.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <memory>
#include <vector>

#include "deltacast/check.h"
#include "deltacast/serial_communicator.h"

namespace deltacast {
namespace {

TEST(FaultPlan, FromEnvironmentValues) {
  EXPECT_FALSE(parse_fault_plan(nullptr, nullptr).has_value());
  EXPECT_FALSE(parse_fault_plan(nullptr, "3").has_value());
  const auto plan = parse_fault_plan("2", nullptr);
  ASSERT_TRUE(plan.has_value());
  EXPECT_EQ(plan->rank, 2);
  EXPECT_EQ(plan->after_calls, 0u);
  const auto later = parse_fault_plan("0", "17");
  ASSERT_TRUE(later.has_value());
  EXPECT_EQ(later->rank, 0);
  EXPECT_EQ(later->after_calls, 17u);
}

TEST(FaultPlan, RefusesWhatIsNotACount) {
  for (const char* bad : {"", "-1", "x", "1.5", " 1", "1 ", "99999999999999999999999"}) {
    EXPECT_THROW(parse_fault_plan(bad, nullptr), UserError) << bad;
    EXPECT_THROW(parse_fault_plan("0", bad), UserError) << bad;
  }
  EXPECT_THROW(parse_fault_plan("4294967296", nullptr), UserError);
}

// Exercises every collective once: seven calls.
void use_every_call(Communicator& comm) {
  comm.barrier();
  std::vector<double> d{1.0, 2.0};
  comm.allreduce(d, ReduceOp::Sum);
  std::vector<std::uint64_t> u{3};
  comm.allreduce(u, ReduceOp::Max);
  const std::vector<std::byte> record(4, std::byte{7});
  EXPECT_EQ(comm.allgather(record), record);
  const std::vector<std::size_t> counts{record.size()};
  EXPECT_EQ(comm.gatherv(record, counts, 0), record);
  std::vector<std::byte> b(3, std::byte{1});
  comm.broadcast(b, 0);
  EXPECT_EQ(comm.alltoallv(record, counts, counts), record);
}

TEST(FaultInjectingCommunicator, ForwardsAndCountsLikeTheInnerOne) {
  SerialCommunicator plain;
  use_every_call(plain);
  // Rank 1 does not exist in a one-rank job: the plan never fires.
  auto wrapped =
      make_fault_injecting_communicator(std::make_unique<SerialCommunicator>(), FaultPlan{1, 0});
  EXPECT_EQ(wrapped->rank(), 0);
  EXPECT_EQ(wrapped->size(), 1);
  use_every_call(*wrapped);
  EXPECT_EQ(wrapped->counters().bytes_to_self, plain.counters().bytes_to_self);
  EXPECT_EQ(wrapped->counters().messages_to_self, plain.counters().messages_to_self);
  EXPECT_EQ(wrapped->counters().bytes_sent, 0u);
}

TEST(FaultInjectingCommunicatorDeathTest, ExitsAtTheCallAfterTheLastAllowed) {
  ::testing::FLAGS_gtest_death_test_style = "threadsafe";
  // Seven calls pass; the eighth (the barrier) ends the process with status 9 and names the rank.
  EXPECT_EXIT(
      {
        auto comm = make_fault_injecting_communicator(std::make_unique<SerialCommunicator>(),
                                                      FaultPlan{0, 7});
        use_every_call(*comm);
        comm->barrier();
        std::exit(0);
      },
      ::testing::ExitedWithCode(9), "rank 0 exits abruptly after 7 collective calls");
  EXPECT_EXIT(
      {
        auto comm = make_fault_injecting_communicator(std::make_unique<SerialCommunicator>(),
                                                      FaultPlan{0, 7});
        use_every_call(*comm);
        std::exit(0);
      },
      ::testing::ExitedWithCode(0), "");
}

}  // namespace
}  // namespace deltacast
