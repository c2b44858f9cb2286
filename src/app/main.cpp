// deltacast: every MPI rank is one node of a virtual Touchstone-Delta-style multicomputer.
#include <mpi.h>

// The program is built against the host's mpi.h, its SMPI variant against SimGrid's
// (cmake/DeltacastSmpi.cmake); a target that mixed them up would fail here.
#if defined(DELTACAST_SMPI) != defined(SMPI_H)
#error "DELTACAST_SMPI goes with SimGrid's mpi.h, and only with it"
#endif

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <iostream>
#include <memory>
#include <new>
#include <span>
#include <string>
#include <vector>

// After the standard headers, which define __GLIBC__.
#if defined(__GLIBC__)
#include <malloc.h>
#endif
#if defined(__linux__)
#include <sched.h>
#endif

#include "deltacast/check.h"
#include "deltacast/collective.h"
#include "deltacast/fault_communicator.h"
#include "deltacast/frame_loop.h"
#include "deltacast/image_io.h"
#include "deltacast/memory_budget.h"
#include "deltacast/mpi_communicator.h"
#include "deltacast/options.h"
#include "deltacast/output_file.h"
#include "deltacast/output_paths.h"

namespace {

// The folders that preparing `path` will create: a run that fails its checks takes them away again,
// so that it leaves nothing behind.
void add_missing_folders(const std::string& path, std::vector<std::filesystem::path>* missing) {
  std::error_code ec;
  for (auto dir = std::filesystem::path(path).parent_path();
       !dir.empty() && !std::filesystem::exists(dir, ec); dir = dir.parent_path()) {
    missing->push_back(dir);
  }
}

// std::cerr is unbuffered, so `<<` pieces are separate writes that mpirun may interleave with other
// ranks' output or tag one by one; the line goes out in one write.
void print_error(const std::string& message) {
  const std::string line = "deltacast: error: " + message + "\n";
  std::cerr.write(line.data(), static_cast<std::streamsize>(line.size()));
  std::cerr.flush();
}

int world_rank() {
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  return rank;
}

void remove_created_folders(std::vector<std::filesystem::path> folders) {
  // Deepest first; remove() leaves a folder that is not empty.
  std::sort(folders.begin(), folders.end(),
            [](const auto& a, const auto& b) { return a.native().size() > b.native().size(); });
  std::error_code ec;
  for (const auto& dir : folders) std::filesystem::remove(dir, ec);
}

// Open MPI binds each rank to one core by default, where render threads would take turns: one
// line from rank 0 when some rank has fewer CPUs to run on than --threads (collective).
void warn_if_threads_share_a_cpu(deltacast::Communicator& comm, int threads) {
  if (threads <= 1) return;
  std::uint64_t cpus = static_cast<std::uint64_t>(threads);
#if defined(__linux__)
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) == 0) {
    cpus = static_cast<std::uint64_t>(CPU_COUNT(&set));
  }
#endif
  cpus = comm.allreduce(cpus, deltacast::ReduceOp::Min);
  if (comm.rank() == deltacast::kRoot && cpus < static_cast<std::uint64_t>(threads)) {
    const std::string line = "deltacast: warning: --threads " + std::to_string(threads) +
                             " but a rank may run on only " + std::to_string(cpus) +
                             " CPU(s), so its threads take turns; mpirun binds each rank to a "
                             "core unless given --bind-to none (or --map-by slot:PE=" +
                             std::to_string(threads) + ")\n";
    std::cerr.write(line.data(), static_cast<std::streamsize>(line.size()));
  }
}

// The checks of the options against the rank count and the clock, and at rank 0 the output
// paths, whose missing folders are made (and recorded in `created`). Throws UserError.
void check_before_work(deltacast::Communicator& comm, const deltacast::Options& options,
                       std::vector<std::filesystem::path>* created_folders) {
  using namespace deltacast;
  validate_for_ranks(options, comm.size());
  if (comm.clock_is_simulated()) validate_for_simulated_clock(options);
  if (comm.rank() != kRoot) return;
  check_output_paths(options, comm.size());
  std::vector<std::filesystem::path>& created = *created_folders;
  const auto prepare_path = [&](const std::string& path, const char* option) {
    const std::size_t known = created.size();
    add_missing_folders(path, &created);
    for (std::size_t i = known; i < created.size(); ++i) {
      register_created_folder(created[i].string());
    }
    prepare_output_path(path, option);
  };
  if (!options.no_output && !options.redistribution_only) {
    prepare_path(frame_path(options.output, 0, options.frames), "--output");
    if (!options.png.empty()) prepare_path(frame_path(options.png, 0, options.frames), "--png");
  }
  if (!options.report_path.empty()) prepare_path(options.report_path, "--report");
  if (!options.dump_local_dir.empty()) {
    prepare_path(dump_local_path(options.dump_local_dir, 0, 0), "--dump-local");
  }
}

// Checks every rank can make before any work: the options, the decomposition, the output paths.
// Returns the parsed options, or an exit code when the run should end here.
// `created` receives the output folders made here (rank 0), for a run that fails later to remove.
int prepare(deltacast::Communicator& comm, int argc, char** argv, deltacast::Options* options,
            std::vector<std::filesystem::path>* created_folders) {
  using namespace deltacast;
  std::vector<std::filesystem::path>& created = *created_folders;
  ParseResult parsed;
  try {
    // Parsing and reading the inputs (open_inputs) are the same on every rank; the output checks
    // are rank 0's. A rank that failed alone (its own output check, say) is heard too: the lowest
    // failing rank speaks for all.
    parsed = agreed(comm, [&] {
      ParseResult p = parse_options(argc, argv);
      if (!p.exit_now) {
        open_inputs(p.options);
        check_before_work(comm, p.options, &created);
      }
      return p;
    });
  } catch (const AgreedUserError& e) {
    remove_created_folders(created);
    if (comm.rank() == kRoot) print_error(e.what());
    return 2;
  }
  if (parsed.exit_now) {
    if (comm.rank() == kRoot) std::cout << parsed.message << "\n";
    return 0;
  }
  *options = std::move(parsed.options);
  // Every rank's memory against its limits, before any of it is allocated.
  if (const std::string memory = check_memory(comm, *options); !memory.empty()) {
    remove_created_folders(created);
    if (comm.rank() == kRoot) print_error(memory);
    return 2;
  }
  if (comm.rank() == kRoot && !options->quiet) {
    for (const std::string& warning : options->warnings) {
      const std::string line = "deltacast: warning: " + warning + "\n";
      std::cerr.write(line.data(), static_cast<std::streamsize>(line.size()));
    }
  }
  warn_if_threads_share_a_cpu(comm, options->render.threads);
  return -1;
}

}  // namespace

int main(int argc, char** argv) {
#if defined(__GLIBC__)
  // The per-frame buffers (local image, messages, the gathered frame) are freed and allocated
  // again every frame; served from the heap rather than fresh mappings, their pages are not
  // faulted in and zeroed anew each frame.
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 128 << 20);
#endif
  // The MPI library's threads start with SIGINT/SIGTERM blocked; after MPI_Init this handler, not
  // one the library may set, takes them, on this thread only.
  deltacast::block_terminating_signals();
  // Render threads run beside the main thread, which alone calls MPI (Open MPI and SMPI both
  // provide this level; a library that provided less would still see MPI called from one thread).
  int provided = MPI_THREAD_SINGLE;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  deltacast::install_signal_cleanup();
  int code = 0;
  std::vector<std::filesystem::path> created;
  try {
    std::unique_ptr<deltacast::Communicator> comm = deltacast::make_mpi_communicator();
    // Test hook (tests/fault): one rank dies mid-run the way a crashed node would.
    if (const auto plan = deltacast::parse_fault_plan(std::getenv("DELTACAST_FAULT_RANK"),
                                                      std::getenv("DELTACAST_FAULT_AFTER"))) {
      comm = deltacast::make_fault_injecting_communicator(std::move(comm), *plan);
    }
    deltacast::Options options;
    code = prepare(*comm, argc, argv, &options, &created);
    if (code < 0) {
      try {
        comm->set_simulated_receive_overhead(options.machine.receive_overhead_s);
        deltacast::run_frames(*comm, options, std::cout);
        code = 0;
      } catch (const deltacast::AgreedUserError& e) {
        // Every rank has it (bad data found while reading blocks): one line, a clean exit, and
        // the output folders made for this run taken away again.
        remove_created_folders(created);
        if (comm->rank() == deltacast::kRoot) print_error(e.what());
        code = 2;
      } catch (const deltacast::AgreedRunError& e) {
        // Every rank has it (an output the root could not write): one line, the same exit.
        remove_created_folders(created);
        if (comm->rank() == deltacast::kRoot) print_error(e.what());
        code = 3;
      }
    }
  } catch (const std::bad_alloc&) {
    // Past the estimate of prepare(): only this rank may know, so it speaks and ends the job.
    remove_created_folders(created);
    print_error(
        "out of memory on rank " + std::to_string(world_rank()) +
        " in the middle of the run: give more ranks, a smaller volume or a smaller --image");
    MPI_Abort(MPI_COMM_WORLD, 3);
  } catch (const std::exception& e) {
    // A failure on one rank mid-frame: the others may be waiting in a collective, so end the job.
    remove_created_folders(created);
    print_error(e.what());
    MPI_Abort(MPI_COMM_WORLD, 3);
  }
  MPI_Finalize();
  return code;
}
