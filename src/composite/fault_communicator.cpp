#include "deltacast/fault_communicator.h"

#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "deltacast/check.h"

namespace deltacast {

namespace {

std::uint64_t parse_count(const char* text, const char* variable) {
  const std::string_view s(text);
  std::uint64_t value = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size()) {
    throw UserError(std::string(variable) + "=" + std::string(s) + ": give a non-negative integer");
  }
  return value;
}

class FaultInjectingCommunicator final : public Communicator {
 public:
  FaultInjectingCommunicator(std::unique_ptr<Communicator> inner, FaultPlan plan)
      : Communicator(inner->rank(), inner->size()), inner_(std::move(inner)), plan_(plan) {}

  double now() const override { return inner_->now(); }
  void simulate_compute(double seconds) override { inner_->simulate_compute(seconds); }
  bool clock_is_simulated() const override { return inner_->clock_is_simulated(); }
  bool launcher_relays_output() const override { return inner_->launcher_relays_output(); }
  void set_simulated_receive_overhead(double seconds) override {
    inner_->set_simulated_receive_overhead(seconds);
  }

 protected:
  void do_barrier() override {
    step();
    inner_->barrier();
  }
  void do_allreduce(std::span<double> values, ReduceOp op) override {
    step();
    inner_->allreduce(values, op);
  }
  void do_allreduce(std::span<std::uint64_t> values, ReduceOp op) override {
    step();
    inner_->allreduce(values, op);
  }
  std::vector<std::byte> do_allgather(std::span<const std::byte> record) override {
    step();
    return inner_->allgather(record);
  }
  std::vector<std::byte> do_gatherv(std::span<const std::byte> mine,
                                    std::span<const std::size_t> counts_at_root,
                                    int root) override {
    step();
    return inner_->gatherv(mine, counts_at_root, root);
  }
  void do_broadcast(std::span<std::byte> bytes, int root) override {
    step();
    inner_->broadcast(bytes, root);
  }
  std::vector<std::byte> do_alltoallv(std::span<const std::byte> send,
                                      std::span<const std::size_t> send_counts,
                                      std::span<const std::size_t> recv_counts) override {
    step();
    return inner_->alltoallv(send, send_counts, recv_counts);
  }
  std::vector<std::vector<std::byte>> do_exchange(std::span<const SendBuffer> sends,
                                                  std::span<const ReceiveSpec> receives) override {
    step();
    return inner_->exchange(sends, receives);
  }

 private:
  void step() {
    if (rank() != plan_.rank || calls_++ < plan_.after_calls) return;
    // One write, so the line is not split by other ranks' output; then no destructor, no flush of
    // buffered output, no MPI_Finalize: the way a crashed process leaves.
    const std::string line = "deltacast: fault injection: rank " + std::to_string(rank()) +
                             " exits abruptly after " + std::to_string(plan_.after_calls) +
                             " collective calls\n";
    std::fwrite(line.data(), 1, line.size(), stderr);
    std::fflush(stderr);
    std::_Exit(9);
  }

  std::unique_ptr<Communicator> inner_;
  FaultPlan plan_;
  std::uint64_t calls_ = 0;
};

}  // namespace

std::optional<FaultPlan> parse_fault_plan(const char* rank_text, const char* after_text) {
  if (rank_text == nullptr) return std::nullopt;
  FaultPlan plan;
  const std::uint64_t rank = parse_count(rank_text, "DELTACAST_FAULT_RANK");
  if (rank > 1u << 30) {
    throw UserError("DELTACAST_FAULT_RANK=" + std::string(rank_text) + ": give a rank number");
  }
  plan.rank = static_cast<int>(rank);
  if (after_text != nullptr) plan.after_calls = parse_count(after_text, "DELTACAST_FAULT_AFTER");
  return plan;
}

std::unique_ptr<Communicator> make_fault_injecting_communicator(std::unique_ptr<Communicator> inner,
                                                                FaultPlan plan) {
  DELTACAST_CHECK(inner != nullptr);
  return std::make_unique<FaultInjectingCommunicator>(std::move(inner), plan);
}

}  // namespace deltacast
