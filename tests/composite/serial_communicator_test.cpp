#include "deltacast/serial_communicator.h"

#include <gtest/gtest.h>

#include "deltacast/check.h"
#include "deltacast/collective.h"

namespace deltacast {
namespace {

std::vector<std::byte> bytes_of(std::initializer_list<int> values) {
  std::vector<std::byte> bytes;
  for (int v : values) bytes.push_back(static_cast<std::byte>(v));
  return bytes;
}

TEST(SerialCommunicator, IsOneRank) {
  SerialCommunicator comm;
  EXPECT_EQ(comm.rank(), 0);
  EXPECT_EQ(comm.size(), 1);
  comm.barrier();
  EXPECT_EQ(comm.allreduce(2.5, ReduceOp::Sum), 2.5);
  EXPECT_EQ(comm.allreduce(std::uint64_t{7}, ReduceOp::Max), 7u);
  EXPECT_TRUE(comm.all_agree(true));
  EXPECT_FALSE(comm.all_agree(false));
}

TEST(SerialCommunicator, CollectivesCopy) {
  SerialCommunicator comm;
  const auto record = bytes_of({1, 2, 3});
  EXPECT_EQ(comm.allgather(record), record);
  const std::size_t counts[] = {3};
  EXPECT_EQ(comm.gatherv(record, counts, 0), record);
  const std::size_t wrong[] = {2};
  EXPECT_THROW(comm.gatherv(record, wrong, 0), InternalError);
  auto b = record;
  comm.broadcast(b, 0);
  EXPECT_EQ(b, record);
  EXPECT_EQ(comm.alltoallv(record, counts, counts), record);
  EXPECT_THROW(comm.alltoallv(record, wrong, wrong), InternalError);
}

TEST(SerialCommunicator, ExchangeWithItself) {
  SerialCommunicator comm;
  const auto a = bytes_of({1, 2}), b = bytes_of({3});
  const SendBuffer sends[] = {{0, a}, {0, b}};
  const ReceiveSpec receives[] = {{0, 2}, {0, 1}};
  const auto got = comm.exchange(sends, receives);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0], a);
  EXPECT_EQ(got[1], b);
  const ReceiveSpec wrong[] = {{0, 1}, {0, 1}};
  EXPECT_THROW(comm.exchange(sends, wrong), InternalError);
}

TEST(SerialCommunicator, BytesToSelfAreNotNetworkTraffic) {
  SerialCommunicator comm;
  const auto record = bytes_of({1, 2, 3, 4, 5});
  comm.allgather(record);
  const SendBuffer sends[] = {{0, record}};
  const ReceiveSpec receives[] = {{0, 5}};
  comm.exchange(sends, receives);
  EXPECT_EQ(comm.counters().bytes_sent, 0u);
  EXPECT_EQ(comm.counters().messages_sent, 0u);
  EXPECT_EQ(comm.counters().bytes_to_self, 10u);
  EXPECT_EQ(comm.counters().messages_to_self, 2u);
  EXPECT_EQ(comm.counters().bytes_to, (std::vector<std::uint64_t>{10}));
  comm.reset_counters();
  EXPECT_EQ(comm.counters().bytes_to_self, 0u);
  EXPECT_EQ(comm.counters().bytes_to, (std::vector<std::uint64_t>{0}));
}

TEST(Collective, GatherToRootKeepsTheType) {
  SerialCommunicator comm;
  struct Record {
    double seconds;
    std::uint64_t count;
  };
  const Record mine{1.5, 42};
  const std::vector<Record> all = gather_to_root(comm, std::span<const Record>(&mine, 1), kRoot);
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].seconds, 1.5);
  EXPECT_EQ(all[0].count, 42u);
  const std::vector<std::uint64_t> row{3, 4};
  EXPECT_EQ(gather_to_root(comm, std::span<const std::uint64_t>(row), kRoot), row);
}

TEST(Collective, AgreedPassesValuesAndErrorsOn) {
  SerialCommunicator comm;
  EXPECT_EQ(agreed(comm, [] { return 7; }), 7);
  try {
    (void)agreed(comm, []() -> int { throw UserError("--x 3 is out of range"); });
    FAIL() << "no error";
  } catch (const AgreedUserError& e) {
    EXPECT_STREQ(e.what(), "--x 3 is out of range");
  }
}

}  // namespace
}  // namespace deltacast
