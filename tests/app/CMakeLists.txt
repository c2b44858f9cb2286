# tests of deltacast::app

# Options: defaults, where each value lands, every bad value refused with one line; frame paths.
deltacast_add_unit_test(NAME options_test SOURCES options_test.cpp LIBS deltacast::app)

# Image partition's brick cache against an independent count.
deltacast_add_unit_test(NAME image_partition_test SOURCES image_partition_test.cpp
                        LIBS deltacast::app)

# Per-frame reduction, emulated time and the report formats.
deltacast_add_unit_test(NAME frame_stats_test SOURCES frame_stats_test.cpp
                        LIBS deltacast::app nlohmann_json::nlohmann_json)

# Bad-input matrix: the executable under mpiexec with inputs a user can get wrong. Each run must
# end, exit non-zero, print one error line from rank 0 and leave no file behind.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
# Under the sanitizers at 4 ranks only, which run every case (a few need more than one rank): the
# parsing and checking code is the same at 1 rank, whose copy the plain build runs.
set(bad_input_flags)
set(bad_input_ranks 1 4)
if(DELTACAST_SANITIZE)
    list(APPEND bad_input_flags --sanitized)
    set(bad_input_ranks 4)
endif()
foreach(np IN LISTS bad_input_ranks)
    add_test(NAME app_bad_input.np${np}
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/bad_input_matrix.py
                     --exe $<TARGET_FILE:deltacast> --ranks ${np} ${bad_input_flags}
                     -- ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${np} ${DELTACAST_MPIEXEC_FLAGS})
    set_tests_properties(app_bad_input.np${np} PROPERTIES TIMEOUT 600 PROCESSORS 1 LABELS mpi
                         ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
endforeach()

# --threads under mpirun: a warning when a rank is bound to fewer CPUs than its threads.
add_test(NAME app_thread_binding
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/thread_binding_test.py
                 --exe $<TARGET_FILE:deltacast> -- ${MPIEXEC_EXECUTABLE} ${DELTACAST_MPIEXEC_FLAGS})
set_tests_properties(app_thread_binding PROPERTIES TIMEOUT 300 PROCESSORS 2 LABELS mpi
                     ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")

# Keyframed camera paths: format, interpolation, frame times, malformed files.
deltacast_add_unit_test(NAME camera_path_test SOURCES camera_path_test.cpp LIBS deltacast::app)
target_compile_definitions(camera_path_test PRIVATE DELTACAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Transfer-function presets: the embedded table, their range, selection and fitting.
deltacast_add_unit_test(NAME tf_presets_test SOURCES tf_presets_test.cpp LIBS deltacast::app)
target_compile_definitions(tf_presets_test PRIVATE DELTACAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Progress line, peak memory, render imbalance, report columns, dump file names.
deltacast_add_unit_test(NAME run_feedback_test SOURCES run_feedback_test.cpp
                        LIBS deltacast::app nlohmann_json::nlohmann_json)

# Output files (temporaries, renames, links refused) and input files that are not regular files.
deltacast_add_unit_test(NAME output_file_test SOURCES output_file_test.cpp LIBS deltacast::app)

# Each rank's memory estimated up front and checked against RLIMIT_AS, the cgroup and MemAvailable.
deltacast_add_unit_test(NAME memory_budget_test SOURCES memory_budget_test.cpp LIBS deltacast::app)
