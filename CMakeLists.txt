cmake_minimum_required(VERSION 3.25)
project(deepgesture VERSION 0.1 LANGUAGES C CXX)

# ---- build type and flags ---------------------------------------------------
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

option(DG_NATIVE "Tune for this CPU (-march=native); turn off for portable binaries" ON)
option(DG_BUILD_TESTS "Build the test suite" ON)

# GCC 12 warns falsely inside its own AVX-512 intrinsics as Eigen uses them.
add_compile_options(-Wall -Wextra -Wno-unused-parameter -Wno-maybe-uninitialized)
if(DG_NATIVE)
  add_compile_options(-march=native)
endif()
# Never -ffast-math: the gradient checks and the PyTorch parity tests need IEEE semantics.

# ---- dependencies (Debian 12 packages; scripts/setup.sh installs them) -------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(cxxopts REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)
pkg_check_modules(SOXR REQUIRED IMPORTED_TARGET soxr)
pkg_check_modules(EBUR128 REQUIRED IMPORTED_TARGET libebur128)
pkg_check_modules(FASTTEXT REQUIRED IMPORTED_TARGET fasttext)
# PyTorch .pt checkpoints are zip archives (tensor/torch_file).
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)

# ---- the library -------------------------------------------------------------
# Layers depend one way: tensor <- autograd <- nn <- diffusion; data needs only tensor.
# tests/layering checks that no source includes a layer above its own.
set(DG_MODEL_LAYERS tensor autograd nn diffusion)
set(DG_MODEL_SOURCES)
foreach(layer ${DG_MODEL_LAYERS})
  file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/${layer}/*.cpp)
  list(APPEND DG_MODEL_SOURCES ${_src})
endforeach()
# Eigen's vectorised sin/cos (Generator::normal) trip GCC 12's -Wuninitialized inside its own
# _mm512_undefined_epi32(); silenced for that file only.
set_source_files_properties(${CMAKE_SOURCE_DIR}/src/tensor/rng.cpp PROPERTIES COMPILE_OPTIONS -Wno-uninitialized)
file(GLOB DG_DATA_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/data/*.cpp)
# eval: the metrics of dg-eval (needs only tensor and data).
file(GLOB DG_EVAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/eval/*.cpp)

function(dg_configure_library target)
  target_include_directories(${target} PUBLIC ${CMAKE_SOURCE_DIR}/src ${HDF5_INCLUDE_DIRS})
  target_link_libraries(${target} PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX ${HDF5_C_LIBRARIES}
                        yaml-cpp PkgConfig::SNDFILE PkgConfig::SOXR PkgConfig::EBUR128 PkgConfig::FASTTEXT
                        PkgConfig::LIBZIP)
endfunction()

# The one library the programs and tests link (float32).
add_library(deepgesture STATIC ${DG_MODEL_SOURCES} ${DG_DATA_SOURCES} ${DG_EVAL_SOURCES})
dg_configure_library(deepgesture)

# The same model code compiled with real = double, for central-difference gradient checks.
# Its symbols live in the inline namespace dg::f64, so it can be linked beside `deepgesture`.
add_library(deepgesture_f64 STATIC ${DG_MODEL_SOURCES})
dg_configure_library(deepgesture_f64)
target_compile_definitions(deepgesture_f64 PUBLIC DG_REAL_DOUBLE=1)
set_target_properties(deepgesture_f64 PROPERTIES EXCLUDE_FROM_ALL $<NOT:$<BOOL:${DG_BUILD_TESTS}>>)

# ---- programs ------------------------------------------------------------------
# apps/dg-NAME.cpp is program dg-NAME; files in apps/dg-NAME/ (its subcommands) and apps/common/
# are linked into it. dg-bench also links the benchmarks in bench/.
file(GLOB DG_APP_COMMON CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/apps/common/*.cpp)
add_library(dg_app_common STATIC ${DG_APP_COMMON})
target_include_directories(dg_app_common PUBLIC ${CMAKE_SOURCE_DIR}/apps/common)
target_link_libraries(dg_app_common PUBLIC deepgesture cxxopts::cxxopts)

file(GLOB DG_APPS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/apps/dg-*.cpp)
foreach(app_src ${DG_APPS})
  get_filename_component(app ${app_src} NAME_WE)
  file(GLOB _sub CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/apps/${app}/*.cpp)
  add_executable(${app} ${app_src} ${_sub})
  target_link_libraries(${app} PRIVATE dg_app_common)
endforeach()
file(GLOB DG_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/*.cpp)
if(TARGET dg-bench)
  target_sources(dg-bench PRIVATE ${DG_BENCH_SOURCES})
  target_include_directories(dg-bench PRIVATE ${CMAKE_SOURCE_DIR}/bench)
  target_compile_definitions(dg-bench PRIVATE DG_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()

# ---- tests -----------------------------------------------------------------------
if(DG_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
