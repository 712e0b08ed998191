# The Python module silo_dem: a package (python/silo_dem/*.py) around the extension _core
# (python/*.cpp), which compiles the layers' sources again as position-independent code (the
# static libraries of the silo binary are not) with the CLI's commands, so that silo_dem.run is
# silo run. The package is assembled in build/python/silo_dem, where the tests import it.
# Debian's python3, whose dist-packages the .deb fills, unless told otherwise (an interpreter
# earlier on PATH, pyenv's say, would get a module the system's Python does not load).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
set(PYTHON_EXECUTABLE ${Python3_EXECUTABLE})  # pybind11's own search
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
set(Python3_EXECUTABLE ${Python3_EXECUTABLE} PARENT_SCOPE)  # tests/ runs pytest with it
find_package(pybind11 CONFIG)
if(NOT pybind11_FOUND)
  message(FATAL_ERROR "the Python module needs pybind11: apt-get install pybind11-dev (or configure with -DSILO_PYTHON=OFF)")
endif()

get_property(layer_sources GLOBAL PROPERTY SILO_LAYER_SOURCES)
list(TRANSFORM layer_sources PREPEND ${CMAKE_SOURCE_DIR}/)
list(TRANSFORM SILO_CLI_SOURCES PREPEND ${CMAKE_SOURCE_DIR}/ OUTPUT_VARIABLE cli_sources)
# NO_EXTRAS: no link-time optimisation, so the module's code is compiled as the binary's is.
pybind11_add_module(_core NO_EXTRAS module.cpp scenario_bindings.cpp simulation_bindings.cpp ${layer_sources} ${cli_sources})
target_include_directories(_core PRIVATE ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(_core PRIVATE box2d::box2d Eigen3::Eigen nlohmann_json::nlohmann_json Boost::headers CLI11::CLI11
                      Threads::Threads OpenMP::OpenMP_CXX)
add_dependencies(_core silo_version)
set(package_dir ${CMAKE_BINARY_DIR}/python/silo_dem)
set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${package_dir})

file(GLOB package_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/silo_dem/*.py)
set(copied)
foreach(f ${package_files})
  get_filename_component(name ${f} NAME)
  add_custom_command(OUTPUT ${package_dir}/${name} COMMAND ${CMAKE_COMMAND} -E copy_if_different ${f} ${package_dir}/${name}
                     DEPENDS ${f})
  list(APPEND copied ${package_dir}/${name})
endforeach()
add_custom_target(silo_dem_package ALL DEPENDS ${copied})
add_dependencies(_core silo_dem_package)

# Debian's place for modules of every Python 3 (the .deb installs under /usr).
set(SILO_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING "where cmake --install puts silo_dem, under the prefix")
install(TARGETS _core LIBRARY DESTINATION ${SILO_PYTHON_INSTALL_DIR}/silo_dem)
install(FILES ${package_files} DESTINATION ${SILO_PYTHON_INSTALL_DIR}/silo_dem)
