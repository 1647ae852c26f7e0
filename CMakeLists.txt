cmake_minimum_required(VERSION 3.22)
project(foos VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Warnings everywhere. No fused multiply-add contraction, so a physics run gives the same bits
# whatever the CPU (the determinism golden hash depends on it).
add_compile_options(-Wall -Wextra -ffp-contract=off)
# Vector units for Eigen (the learners' MLP ran 2.5x slower with SSE2 only, bench_learning).
# For every target alike: Eigen's fixed-size types are aligned by them, so files compiled with
# and without would disagree on struct layouts (seen: garbage through foos vision track once
# only the learning library had them). AVX2 + FMA: x86 CPUs since about 2013;
# -DFOOS_SIMD="" builds without. Our own code keeps -ffp-contract=off, so no FMA changes its
# arithmetic.
set(FOOS_SIMD "-mavx2;-mfma" CACHE STRING "SIMD flags for every target")
add_compile_options(${FOOS_SIMD})

find_package(box2d REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio calib3d aruco)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CLI11 CONFIG REQUIRED)
find_package(Threads REQUIRED)
find_package(fastrtps REQUIRED)
find_package(fastcdr REQUIRED)

enable_testing()
find_package(GTest REQUIRED)
include(GoogleTest)

add_subdirectory(idl)
add_subdirectory(sim2d)
add_subdirectory(control)
add_subdirectory(vision)
add_subdirectory(learning)
add_subdirectory(services)
add_subdirectory(tests)
