#include "mpi_test_main.h"

#include <mpi.h>

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "deltacast/collective.h"
#include "deltacast/mpi_communicator.h"

namespace deltacast::mpi_test {
namespace {

std::unique_ptr<Communicator> g_world;

// Collects every rank's verdict on each test (collective: every rank ends every test). Ranks
// other than the root print only their failed assertions, each line naming the rank.
class RankVerdicts : public ::testing::EmptyTestEventListener {
 public:
  void OnTestPartResult(const ::testing::TestPartResult& part) override {
    if (g_world->rank() == kRoot || !part.failed()) return;
    std::fprintf(stderr, "rank %d: %s:%d: %s\n", g_world->rank(),
                 part.file_name() ? part.file_name() : "?", part.line_number(), part.summary());
  }

  void OnTestEnd(const ::testing::TestInfo& test) override {
    const std::uint8_t failed = test.result()->Failed() ? 1 : 0;
    const std::vector<std::byte> all = g_world->allgather(std::as_bytes(std::span(&failed, 1)));
    if (g_world->rank() != kRoot) return;
    std::string ranks;
    for (std::size_t r = 0; r < all.size(); ++r) {
      if (all[r] != std::byte{0}) ranks += (ranks.empty() ? "" : ", ") + std::to_string(r);
    }
    if (!ranks.empty()) ++failed_tests_;
    std::printf("[ %s ] %s.%s at %d ranks%s\n", ranks.empty() ? "all ranks ok" : "FAILED",
                test.test_suite_name(), test.name(), g_world->size(),
                ranks.empty() ? "" : (": failed on rank(s) " + ranks).c_str());
    std::fflush(stdout);
  }

  // The root's own summary counts only its own verdicts: this line counts every rank's.
  void OnTestProgramEnd(const ::testing::UnitTest&) override {
    if (g_world->rank() != kRoot) return;
    std::printf("%s: %d test(s) failed on some rank\n", failed_tests_ ? "FAILED" : "passed",
                failed_tests_);
    std::fflush(stdout);
  }

 private:
  int failed_tests_ = 0;
};

}  // namespace

Communicator& world() {
  return *g_world;
}

}  // namespace deltacast::mpi_test

int main(int argc, char** argv) {
  int provided = MPI_THREAD_SINGLE;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  ::testing::InitGoogleTest(&argc, argv);
  int failed = 0;
  {
    using namespace deltacast;
    mpi_test::g_world = make_mpi_communicator();
    ::testing::TestEventListeners& listeners = ::testing::UnitTest::GetInstance()->listeners();
    if (mpi_test::g_world->rank() != kRoot)
      delete listeners.Release(listeners.default_result_printer());
    listeners.Append(new mpi_test::RankVerdicts);
    failed = RUN_ALL_TESTS() != 0 ? 1 : 0;
    failed = static_cast<int>(
        mpi_test::g_world->allreduce(static_cast<std::uint64_t>(failed), ReduceOp::Max));
    mpi_test::g_world.reset();
  }
  MPI_Finalize();
  return failed;
}
