# examples/ — a user's project: it finds the installed flexframe package and builds two programs
# against it. Configure it with the prefix flexframe was installed to:
#
#   cmake --install build --prefix /opt/flexframe
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=/opt/flexframe
#   cmake --build build-examples && ./build-examples/double_pendulum
cmake_minimum_required(VERSION 3.22)
project(flexframe_examples LANGUAGES CXX)

find_package(flexframe 0.1 REQUIRED COMPONENTS core components solver)

# the README's rigid pendulum, from the three libraries it uses
add_executable(pendulum pendulum.cpp)
target_link_libraries(pendulum PRIVATE flexframe::components flexframe::solver)

# a flexible double pendulum, through the umbrella target and header
add_executable(double_pendulum double_pendulum.cpp)
target_link_libraries(double_pendulum PRIVATE flexframe::flexframe)
