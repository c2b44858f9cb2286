// The Communicator over MPI. This header does not include mpi.h; only its .cpp does.
#pragma once

#include <memory>

#include "deltacast/communicator.h"

namespace deltacast {

// Collective over MPI_COMM_WORLD. The caller has called MPI_Init (or MPI_Init_thread) and must
// destroy the returned object before MPI_Finalize. The communicator works on a duplicate of
// MPI_COMM_WORLD, so its messages never match anyone else's, with MPI_ERRORS_RETURN set on it:
// every MPI return code goes through one check that throws InternalError naming the call and
// MPI's error string (main catches it and calls MPI_Abort, so no rank is left waiting).
std::unique_ptr<Communicator> make_mpi_communicator();

}  // namespace deltacast
