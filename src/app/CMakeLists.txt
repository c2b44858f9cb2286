# deltacast::app: options, the frame loop, timers, reports, EXR/PNG output; and the executable.
add_library(deltacast_app
  frame_loop.cpp
  frame_stats.cpp
  image_io.cpp
  options.cpp
  report.cpp)
add_library(deltacast::app ALIAS deltacast_app)
target_include_directories(deltacast_app PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(deltacast_app
  PUBLIC deltacast::render deltacast::composite deltacast::mesh_map deltacast::volume glm::glm
  PRIVATE OpenEXR::OpenEXR PNG::PNG CLI11::CLI11 nlohmann_json::nlohmann_json)
deltacast_target_defaults(deltacast_app)

add_executable(deltacast main.cpp)
target_link_libraries(deltacast PRIVATE deltacast::app MPI::MPI_CXX)
deltacast_target_defaults(deltacast)
