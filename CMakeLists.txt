cmake_minimum_required(VERSION 3.25)
project(silo_dem VERSION 0.1.0 LANGUAGES CXX)

# Release by default: the simulator is useless at -O0.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# No -march=native and no -ffast-math: results must be bit-identical on every x86-64 machine
# that runs the same binary, and the tests compare bits.
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
# sqrt need not set errno, and floating-point exceptions are never trapped (nothing here enables
# them): sqrt is one instruction, and the force loop, which selects Coulomb or not without a
# branch, vectorises. The values are the same.
add_compile_options(-fno-math-errno -fno-trapping-math)
# No fused multiply-adds, whatever the instructions a function is compiled for: the loops also
# compiled for AVX2 (native_backend/step_vectors.h) must round as their SSE2 versions do.
add_compile_options(-ffp-contract=off)

find_package(box2d REQUIRED)      # used by box2d_backend/ (its own issue)
find_package(Eigen3 REQUIRED)     # fits: Levenberg-Marquardt from Eigen's unsupported modules (src/fit.h)
find_package(CLI11 REQUIRED)
find_package(doctest REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenMP REQUIRED)   # threads inside one member (src/parallel_for.h); libgomp comes with g++

# Program version: project version plus the git commit, so results name what produced them.
# Regenerated at every build (cmake/version.cmake), not just when CMake configures.
add_custom_target(silo_version
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${CMAKE_BINARY_DIR}/generated/version.h
          -DVERSION=${PROJECT_VERSION} -P ${CMAKE_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/version.h
  COMMENT "version.h from git describe")

set(SILO_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)

# contact/: the force laws, header-only, shared by every backend.
add_library(silo_contact INTERFACE)
target_include_directories(silo_contact INTERFACE ${CMAKE_SOURCE_DIR})

add_library(silo_core STATIC
  src/scenario.cpp
  src/silo_geometry.cpp
  src/filling.cpp
  src/scene_events.cpp
  src/outlet_profile.cpp
  src/ensemble.cpp
  src/member_run.cpp
  src/stability_monitor.cpp
  src/time_step.cpp
  src/checkpoint.cpp
  src/atomic_file.cpp
  src/startup_cpus.cpp
  src/explicit_scene.cpp
  src/trajectory.cpp
  src/impact_theory.cpp
  src/verification.cpp
  src/vtk_output.cpp
  src/movie.cpp
  src/crosscheck.cpp
  src/results.cpp
  src/backend.cpp
  src/fit.cpp
  src/paper_fits.cpp
  src/collapse.cpp
  src/analysis.cpp
  src/sweep.cpp
  src/sweep_tasks.cpp
  src/slurm.cpp
  src/figures.cpp
  src/time_series.cpp
  src/accuracy_study.cpp
  native_backend/native_backend.cpp
  native_backend/cell_list.cpp
  native_backend/step_vectors.cpp
  box2d_backend/box2d_pairs.cpp
  box2d_backend/box2d_backend.cpp
  box2d_backend/box2d_rigid_backend.cpp
)
target_include_directories(silo_core PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
add_dependencies(silo_core silo_version)
target_link_libraries(silo_core PUBLIC silo_contact nlohmann_json::nlohmann_json Threads::Threads OpenMP::OpenMP_CXX box2d::box2d Eigen3::Eigen)
target_compile_options(silo_core PRIVATE ${SILO_WARNINGS})

add_executable(silo src/main.cpp src/cli/sweep_commands.cpp src/cli/bench_command.cpp src/cli/study_command.cpp)
target_link_libraries(silo PRIVATE silo_core CLI11::CLI11)
target_compile_options(silo PRIVATE ${SILO_WARNINGS})

enable_testing()
add_subdirectory(tests)

# Benchmarks: programs that print figures (not tests).
add_executable(silo_bench_effects bench/bench_effects.cpp)
target_link_libraries(silo_bench_effects PRIVATE silo_core)
target_compile_options(silo_bench_effects PRIVATE ${SILO_WARNINGS})
set_target_properties(silo_bench_effects PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
add_executable(silo_memory_streams bench/memory_streams.cpp)
target_compile_options(silo_memory_streams PRIVATE ${SILO_WARNINGS})
set_target_properties(silo_memory_streams PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
