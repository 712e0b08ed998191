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
# compiled for AVX2 (engine/step_vectors.h) must round as their SSE2 versions do.
add_compile_options(-ffp-contract=off)

find_package(box2d REQUIRED)      # used by box2d_backend/ (its own issue)
find_package(Eigen3 REQUIRED)     # fits: Levenberg-Marquardt from Eigen's unsupported modules (src/analysis/fit.h)
find_package(CLI11 REQUIRED)
find_package(doctest REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)
find_package(Boost 1.74 REQUIRED)  # header-only: Student's t quantiles (src/verify/member_test.cpp)
find_package(OpenMP REQUIRED)   # threads inside one member (src/core/parallel_for.h); libgomp comes with g++

# Program version: project version plus the git commit, so results name what produced them.
# Regenerated at every build (cmake/version.cmake), not just when CMake configures.
add_custom_target(silo_version
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${CMAKE_BINARY_DIR}/generated/version.h
          -DVERSION=${PROJECT_VERSION} -P ${CMAKE_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/version.h
  COMMENT "version.h from git describe")

set(SILO_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)

# One library per layer; each links only the layers below it, so an arrow the wrong way fails
# to link (docs/ARCHITECTURE.md; tests/layers_include_only_downward.sh checks the includes):
#   contact <- core <- engine <- native, box2d <- sim <- analysis <- report, verify, cluster <- silo
function(silo_layer name)
  add_library(${name} STATIC ${ARGN})
  set_property(GLOBAL APPEND PROPERTY SILO_LAYER_SOURCES ${ARGN})  # the Python module compiles them again, as PIC
  target_include_directories(${name} PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
  target_compile_options(${name} PRIVATE ${SILO_WARNINGS})
endfunction()

# contact/: the force laws, header-only, shared by every backend.
add_library(silo_contact INTERFACE)
target_include_directories(silo_contact INTERFACE ${CMAKE_SOURCE_DIR})

# src/core/: grains, walls, scene events, checkpoints, the Backend interface.
silo_layer(silo_core
  src/core/silo_geometry.cpp src/core/scene_events.cpp src/core/checkpoint.cpp src/core/atomic_file.cpp
  src/core/startup_cpus.cpp src/core/time_step.cpp src/core/console.cpp)
target_link_libraries(silo_core PUBLIC silo_contact Threads::Threads OpenMP::OpenMP_CXX)

# engine/: the soft-sphere step both soft-sphere backends instantiate.
silo_layer(silo_engine engine/step_vectors.cpp)
target_link_libraries(silo_engine PUBLIC silo_core)

# The backends.
silo_layer(silo_native native_backend/native_backend.cpp native_backend/cell_list.cpp)
target_link_libraries(silo_native PUBLIC silo_engine)
silo_layer(silo_box2d box2d_backend/box2d_pairs.cpp box2d_backend/box2d_backend.cpp box2d_backend/box2d_rigid_backend.cpp)
target_link_libraries(silo_box2d PUBLIC silo_engine box2d::box2d)

# src/sim/: scenarios, filling, a member's run, ensembles, sampling, results.
silo_layer(silo_sim
  src/sim/scenario.cpp src/sim/scenario_schema.cpp src/sim/scenario_checks.cpp src/sim/scenario_materials.cpp src/sim/scenario_species.cpp src/sim/filling.cpp src/sim/outlet_profile.cpp src/sim/member_run.cpp src/sim/clogging.cpp
  src/sim/ensemble.cpp src/sim/stability_monitor.cpp src/sim/results.cpp src/sim/explicit_scene.cpp
  src/sim/trajectory.cpp src/sim/backends.cpp src/sim/time_series.cpp src/sim/vtk_output.cpp)
target_link_libraries(silo_sim PUBLIC silo_native silo_box2d nlohmann_json::nlohmann_json)
add_dependencies(silo_sim silo_version)

# src/analysis/: the paper's fits and the collapse of the profiles.
silo_layer(silo_analysis src/analysis/fit.cpp src/analysis/clogging_analysis.cpp src/analysis/paper_fits.cpp src/analysis/collapse.cpp src/analysis/analysis.cpp
  src/analysis/conventions.cpp src/analysis/member_profile.cpp src/analysis/stationarity.cpp)
target_link_libraries(silo_analysis PUBLIC silo_sim Eigen3::Eigen)

# src/report/, src/verify/, src/cluster/: figures and movies; theory, cross-checks, accuracy;
# sweeps and Slurm.
silo_layer(silo_report src/report/figures.cpp src/report/movie.cpp src/report/export.cpp)
target_link_libraries(silo_report PUBLIC silo_analysis)
silo_layer(silo_verify src/verify/impact_theory.cpp src/verify/verification.cpp src/verify/crosscheck.cpp src/verify/member_test.cpp
  src/verify/convergence.cpp src/verify/accuracy_study.cpp src/verify/lammps_deck.cpp src/verify/lammps_reference.cpp)
target_link_libraries(silo_verify PUBLIC silo_analysis Boost::headers)
silo_layer(silo_cluster src/cluster/sweep.cpp src/cluster/sweep_tasks.cpp src/cluster/slurm.cpp)
target_link_libraries(silo_cluster PUBLIC silo_analysis)
add_dependencies(silo_verify silo_version)
add_dependencies(silo_cluster silo_version)
add_dependencies(silo_report silo_version)

# src/cli/ and src/main.cpp: the command line.
set(SILO_CLI_SOURCES src/cli/common.cpp src/cli/run_command.cpp src/cli/validate_commands.cpp
  src/cli/crosscheck_command.cpp src/cli/verify_command.cpp src/cli/analysis_commands.cpp src/cli/sweep_commands.cpp
  src/cli/bench_command.cpp src/cli/study_command.cpp)
add_executable(silo src/main.cpp ${SILO_CLI_SOURCES})
target_link_libraries(silo PRIVATE silo_report silo_verify silo_cluster CLI11::CLI11)
target_compile_options(silo PRIVATE ${SILO_WARNINGS})

# python/: the silo_dem module (pybind11), the same sources and the CLI's commands.
option(SILO_PYTHON "build the Python module silo_dem (needs pybind11-dev)" ON)
if(SILO_PYTHON)
  add_subdirectory(python)
endif()

enable_testing()
add_subdirectory(tests)

# Benchmarks: programs that print figures (not tests).
add_executable(silo_bench_effects bench/bench_effects.cpp)
target_link_libraries(silo_bench_effects PRIVATE silo_sim)
target_compile_options(silo_bench_effects PRIVATE ${SILO_WARNINGS})
set_target_properties(silo_bench_effects PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
add_executable(silo_memory_streams bench/memory_streams.cpp)
target_compile_options(silo_memory_streams PRIVATE ${SILO_WARNINGS})
set_target_properties(silo_memory_streams PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)

# Install: silo in bin/, the scenarios, docs and examples in share/silo-dem/, where an installed
# silo looks for a scenario path it does not find (src/cli/common.h, installed_scenario).
include(GNUInstallDirs)
install(TARGETS silo RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY scenarios examples DESTINATION ${CMAKE_INSTALL_DATADIR}/silo-dem)
# The study's shipped data without what only a running sweep needs (as .gitignore).
install(DIRECTORY docs DESTINATION ${CMAKE_INSTALL_DATADIR}/silo-dem PATTERN "*.sh" EXCLUDE
        REGEX "/(settled|slurm|checkpoints|failed|dump)$" EXCLUDE PATTERN "snapshot.csv" EXCLUDE PATTERN "run.log" EXCLUDE)
install(FILES README.md LICENSE CITATION.cff DESTINATION ${CMAKE_INSTALL_DATADIR}/silo-dem)
# Where Debian looks: the man page (docs/make_man_page.sh keeps it equal to --help) and the docs.
install(FILES packaging/silo.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
file(GLOB silo_doc_pages ${CMAKE_SOURCE_DIR}/docs/*.md)
install(FILES README.md LICENSE CITATION.cff ${silo_doc_pages} DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/doc/silo-dem)

# A Debian package (cpack -G DEB in the build folder; packaging/test_deb.sh installs and runs it).
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME silo-dem)
set(CPACK_PACKAGE_VENDOR "silo-dem")
set(CPACK_PACKAGE_CONTACT "silo-dem maintainers <silo-dem@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "soft-sphere DEM of granular discharge from 2D silos (Bhateja & Jain 2021)")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "python3 (>= 3.11), python3 (<< 3.12), python3-numpy")  # the silo_dem module
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)  # libbox2d2, libgomp1, libstdc++ from the binary's own links
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "gnuplot-nox, ffmpeg, python3-matplotlib, python3-pandas")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "lammps, python3-lammps")  # silo crosscheck --backends native,lammps
include(CPack)
