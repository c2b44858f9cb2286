# deltacast::app: options, the frame loop, timers, reports, EXR/PNG output; and the executable.
# The transfer-function presets of data/tf/ are compiled in, so an installed binary needs no
# source tree; editing a preset file re-runs the configure step.
set(DELTACAST_TF_PRESETS gaussian ct-bone ct-skin mri)
set(DELTACAST_TF_PRESET_ENTRIES "")
foreach(preset IN LISTS DELTACAST_TF_PRESETS)
  set(preset_file ${PROJECT_SOURCE_DIR}/data/tf/${preset}.tf)
  file(READ ${preset_file} preset_text)
  string(APPEND DELTACAST_TF_PRESET_ENTRIES
         "      {\"${preset}\", R\"deltacast_tf(${preset_text})deltacast_tf\"},\n")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${preset_file})
endforeach()
configure_file(tf_presets_table.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/tf_presets_table.cpp @ONLY)

# Its headers are the program's own (not installed).
deltacast_add_library(app
  SOURCES
    camera_path.cpp
    frame_loop.cpp
    frame_swap.cpp
    frame_stats.cpp
    image_io.cpp
    image_partition.cpp
    memory_budget.cpp
    output_file.cpp
    output_paths.cpp
    options_bind.cpp
    options_bind_render.cpp
    options_check.cpp
    options_cli.cpp
    options_output.cpp
    options_volume.cpp
    peak_memory.cpp
    progress.cpp
    report.cpp
    report_json.cpp
    scene.cpp
    tf_presets.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/tf_presets_table.cpp
  PUBLIC deltacast::render deltacast::composite deltacast::mesh_map deltacast::volume glm::glm
  PRIVATE OpenEXR::OpenEXR PNG::PNG deltacast::cli nlohmann_json::nlohmann_json)

# The version --version prints, from project(VERSION).
configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/include/deltacast/version.h @ONLY)
target_include_directories(deltacast_app PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/include)

add_executable(deltacast main.cpp)
target_link_libraries(deltacast PRIVATE deltacast::app deltacast::mpi_communicator MPI::MPI_CXX)
deltacast_target_defaults(deltacast)

if(DELTACAST_HAVE_SMPI)
  # The SMPI variant (cmake/DeltacastSmpi.cmake): smpirun dlopens the program (one copy per
  # simulated rank) and calls its main, so it is a module, named like the executable, in smpi/.
  add_library(deltacast_smpi MODULE main.cpp)
  set_target_properties(deltacast_smpi PROPERTIES PREFIX "" SUFFIX "" OUTPUT_NAME deltacast
                        LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/smpi)
  target_link_libraries(deltacast_smpi
    PRIVATE deltacast::app deltacast_smpi_communicator deltacast::smpi_mpi)
  deltacast_target_defaults(deltacast_smpi)
endif()

# The SimGrid platform and hostfile for a simulated run (scripts/delta.sh); plain C++, no MPI.
add_executable(deltacast-platform platform_main.cpp)
target_link_libraries(deltacast-platform PRIVATE deltacast::app)
deltacast_target_defaults(deltacast-platform)
