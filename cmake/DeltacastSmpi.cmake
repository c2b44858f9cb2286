# The SMPI variant: deltacast as a module that SimGrid's smpirun loads (one copy per simulated
# rank) and runs as N nodes of a simulated machine (scripts/delta.sh). It is built in the same
# build as the Open MPI program, from the same static libraries: only the two sources that include
# mpi.h (src/composite/mpi_communicator.cpp, src/app/main.cpp) are compiled a second time, against
# SMPI's mpi.h and with DELTACAST_SMPI, in targets of their own (deltacast_smpi_communicator,
# deltacast_smpi), so that Open MPI's mpi.h and SMPI's never meet in one target. The compiler stays
# the plain one: smpicxx's force-included header, which redefines exit, malloc and clock_gettime as
# macros, stays out of the code. A module needs position-independent code, so with the variant on
# every target is built position-independent (-fno-semantic-interposition keeps GCC inlining as it
# does for the executable's PIE code).
#
# DELTACAST_WITH_SMPI: AUTO builds the variant when SimGrid is installed (never under the
# sanitizers, whose runtime smpirun does not load); ON requires it; OFF leaves it out.
set(DELTACAST_WITH_SMPI AUTO CACHE STRING
    "Build the SimGrid SMPI variant of deltacast too: AUTO, ON or OFF")
set_property(CACHE DELTACAST_WITH_SMPI PROPERTY STRINGS AUTO ON OFF)
if(NOT DELTACAST_WITH_SMPI MATCHES "^(AUTO|ON|OFF)$")
  message(FATAL_ERROR "DELTACAST_WITH_SMPI must be AUTO, ON or OFF, not '${DELTACAST_WITH_SMPI}'")
endif()

set(DELTACAST_HAVE_SMPI OFF)
if(NOT DELTACAST_WITH_SMPI STREQUAL "OFF")
  find_path(DELTACAST_SIMGRID_INCLUDE_DIR smpi/mpi.h)
  find_library(DELTACAST_SIMGRID_LIBRARY simgrid)
  find_program(DELTACAST_SMPIRUN smpirun)
  set(smpi_found OFF)
  if(DELTACAST_SIMGRID_INCLUDE_DIR AND DELTACAST_SIMGRID_LIBRARY AND DELTACAST_SMPIRUN)
    set(smpi_found ON)
  endif()
  if(DELTACAST_WITH_SMPI STREQUAL "ON")
    if(NOT smpi_found)
      message(FATAL_ERROR "DELTACAST_WITH_SMPI=ON needs SimGrid's smpi/mpi.h, libsimgrid and "
                          "smpirun (Debian: apt-get install libsimgrid-dev)")
    endif()
    if(DELTACAST_SANITIZE)
      message(FATAL_ERROR "DELTACAST_WITH_SMPI=ON cannot go with DELTACAST_SANITIZE or "
                          "DELTACAST_FUZZ: smpirun does not load the sanitizers' runtime")
    endif()
  endif()
  if(smpi_found AND NOT DELTACAST_SANITIZE)
    set(DELTACAST_HAVE_SMPI ON)
  endif()
endif()
# For scripts/delta.sh, which checks a build folder has the variant before it builds there.
set(DELTACAST_HAVE_SMPI ${DELTACAST_HAVE_SMPI} CACHE INTERNAL "The SMPI variant is built")
message(STATUS "SimGrid SMPI variant (scripts/delta.sh): ${DELTACAST_HAVE_SMPI}")

if(DELTACAST_HAVE_SMPI)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-fno-semantic-interposition)
  endif()
  # SMPI's mpi.h and libsimgrid, for the SMPI targets only.
  add_library(deltacast_smpi_mpi INTERFACE)
  target_include_directories(deltacast_smpi_mpi SYSTEM
    INTERFACE ${DELTACAST_SIMGRID_INCLUDE_DIR}/smpi)
  target_link_libraries(deltacast_smpi_mpi INTERFACE ${DELTACAST_SIMGRID_LIBRARY})
  target_compile_definitions(deltacast_smpi_mpi INTERFACE DELTACAST_SMPI)
  add_library(deltacast::smpi_mpi ALIAS deltacast_smpi_mpi)
endif()
