# A project of your own that uses the wncs libraries from an installed wncs:
#   cmake -S examples/consumer -B build-consumer -DCMAKE_PREFIX_PATH=/where/wncs/is/installed
#   cmake --build build-consumer && build-consumer/tcrit
# (with the .deb installed, /usr is searched anyway: no CMAKE_PREFIX_PATH needed).
cmake_minimum_required(VERSION 3.25)
project(wncs_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(wncs 0.1 REQUIRED)
add_executable(tcrit tcrit.cpp)
target_link_libraries(tcrit PRIVATE wncs::tds)
