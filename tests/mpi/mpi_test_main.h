// The GoogleTest main of the MPI tests (mpi_test_main.cpp): every rank runs every test, in the
// same order, so a test may call collectives; after each test the ranks' verdicts are collected
// and rank 0 reports the test as failed when any rank failed it, naming those ranks. The program
// exits non-zero on every rank when any test failed on any rank.
#pragma once

#include "deltacast/communicator.h"

namespace deltacast::mpi_test {

// The world communicator of the run, for the tests' bodies.
Communicator& world();

}  // namespace deltacast::mpi_test
