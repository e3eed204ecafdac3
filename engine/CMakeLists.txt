# The engine library: header-only templates in include/bagnold (the hot loops, instantiated per
# scene) plus compiled modules in src/ (scene parsing, output, theory, the CLI's commands).
# Sources are globbed so that adding a module never edits this file.
file(GLOB_RECURSE BAGNOLD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)

configure_file(${CMAKE_CURRENT_SOURCE_DIR}/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/bagnold/version.hpp @ONLY)

add_library(bagnold_engine STATIC ${BAGNOLD_SOURCES})
target_include_directories(bagnold_engine PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/include
  ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(bagnold_engine PUBLIC
  Eigen3::Eigen HDF5::HDF5 GSL::gsl Threads::Threads tomlplusplus::tomlplusplus fmt::fmt nlohmann_json::nlohmann_json)
# Eigen's SSE code for 3-vectors (a two-lane packet plus a scalar) slowed the hot loops: vectors
# written lane by lane and reloaded as packets stall store forwarding. Measured at d2fef58 against
# the same source built without this define (medians of 7 interleaved `bagnold run`s, 1000
# spheres, strain 2): 1.06x faster smooth (nu 0.3), 1.12x frictional (nu 0.5, mu 0.5).
# PUBLIC: every user must see the same Eigen.
target_compile_definitions(bagnold_engine PUBLIC EIGEN_DONT_VECTORIZE)

file(GLOB BAGNOLD_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cpp)
add_executable(bagnold ${BAGNOLD_APP_SOURCES})
target_link_libraries(bagnold PRIVATE bagnold_engine CLI11::CLI11)
set_target_properties(bagnold PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

if(BAGNOLD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    file(GLOB BAGNOLD_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
    foreach(src ${BAGNOLD_BENCH_SOURCES})
      get_filename_component(name ${src} NAME_WE)
      add_executable(${name} ${src})
      target_link_libraries(${name} PRIVATE bagnold_engine benchmark::benchmark)
      set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
    endforeach()
  else()
    message(STATUS "Google Benchmark not found: benchmark targets skipped")
  endif()
endif()
