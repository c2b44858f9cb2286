# deltacast::render: camera and rays, the min/max octree, transfer functions, the ray caster and
# adaptive sampling.
deltacast_add_library(render INSTALL
  SOURCES
    adaptive_sampling.cpp
    block_caster.cpp
    block_renderer.cpp
    brick_need.cpp
    camera.cpp
    cell_sampler.cpp
    contribution_mask.cpp
    dvr_kernels.cpp
    dvr_kernels_avx2.cpp
    dvr_light_avx2.cpp
    dvr_kernels_avx512.cpp
    iso_kernels.cpp
    min_max_octree.cpp
    octree_skip.cpp
    sample_range.cpp
    transfer_function.cpp
    workers.cpp
  PUBLIC deltacast::volume glm::glm
  PRIVATE Threads::Threads)

# The eight-lane dvr kernel alone is compiled for AVX2 (and not FMA, which would change the bits);
# the caster calls it only on processors that have AVX2, so one binary runs everywhere. Elsewhere
# the file compiles to nothing (DELTACAST_WIDE_LANES, block_caster.h). The object must define no
# weak code that the linker could take for another object's copy (it would be AVX-encoded): its
# helpers are internal, it reads the caster's tables through pointers taken outside it, and the
# few header inlines it calls (accessors returning a member) are inlined from -O1 up, GCC and
# clang, with or without sanitizers; the test render_avx2_object checks the object. An -O0 build
# emits them out of line and fails that test.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$" AND
   CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(dvr_kernels_avx2.cpp dvr_light_avx2.cpp PROPERTIES COMPILE_OPTIONS
                              "-mavx2;-mno-fma")
  # The sixteen-lane unshaded kernel likewise, for AVX-512 F (with its AVX2), under the same
  # rules and its own object test (render_avx512_object). AVX-512 F includes FMA (clang turns
  # AVX-512 F off with -mno-fma): the build's -ffp-contract=off (cmake/DeltacastFlags.cmake) is
  # what keeps its multiplies and adds apart.
  set_source_files_properties(dvr_kernels_avx512.cpp PROPERTIES COMPILE_OPTIONS "-mavx512f")
endif()
