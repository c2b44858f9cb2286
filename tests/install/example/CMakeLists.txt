# A project outside deltacast's tree that uses the installed package: configure it with
# -DCMAKE_PREFIX_PATH=<the prefix given to cmake --install>.
cmake_minimum_required(VERSION 3.20)
project(deltacast_install_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(deltacast 0.1 CONFIG REQUIRED)
add_executable(render_and_route render_and_route.cpp)
target_link_libraries(render_and_route PRIVATE deltacast::render deltacast::mesh_map)
