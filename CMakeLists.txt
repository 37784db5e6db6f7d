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
add_compile_options(-Wall -Wextra -Wno-unused-parameter $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
if(DG_NATIVE)
  add_compile_options(-march=native)
endif()
# Never -ffast-math: the gradient checks and the PyTorch parity tests need IEEE semantics.

# ---- sanitizers and fuzzing (tests/robust, fuzz/; use a build directory of their own) ----
#   cmake -B build-asan -DDG_SANITIZE=address,undefined            the test suite under ASan+UBSan
#   CC=clang CXX=clang++ cmake -B build-fuzz -DDG_FUZZ=ON -DDG_SANITIZE=address,undefined
set(DG_SANITIZE "" CACHE STRING "Compile and link with -fsanitize=<this>, e.g. address,undefined")
option(DG_FUZZ "Build the libFuzzer targets in fuzz/ (needs clang)" OFF)
if(DG_SANITIZE)
  add_compile_options(-fsanitize=${DG_SANITIZE} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${DG_SANITIZE})
  if(DG_SANITIZE MATCHES "undefined")
    add_compile_options(-fno-sanitize-recover=undefined)  # a UBSan report fails the test
  endif()
endif()
if(DG_FUZZ AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_compile_options(-fsanitize=fuzzer-no-link)  # coverage feedback for the fuzzers
endif()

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
# Automatic transcripts (src/data/transcribe.*): PocketSphinx and its US-English model.
# Debian's pocketsphinx.pc names /usr/include/sphinxbase, which does not exist, and CMake refuses
# an imported target with a missing include folder: the target is made from the existing ones.
pkg_check_modules(POCKETSPHINX REQUIRED pocketsphinx)
pkg_get_variable(POCKETSPHINX_MODELDIR pocketsphinx modeldir)
set(_ps_includes)
foreach(dir ${POCKETSPHINX_INCLUDE_DIRS})
  if(EXISTS ${dir})
    list(APPEND _ps_includes ${dir})
  endif()
endforeach()
add_library(dg_pocketsphinx INTERFACE)
target_include_directories(dg_pocketsphinx SYSTEM INTERFACE ${_ps_includes})
target_link_libraries(dg_pocketsphinx INTERFACE ${POCKETSPHINX_LINK_LIBRARIES})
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
if(POCKETSPHINX_MODELDIR)
  set_source_files_properties(${CMAKE_SOURCE_DIR}/src/data/transcribe.cpp PROPERTIES
                              COMPILE_DEFINITIONS DG_POCKETSPHINX_MODELDIR="${POCKETSPHINX_MODELDIR}")
endif()
# eval: the metrics of dg-eval (needs only tensor and data).
file(GLOB DG_EVAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/eval/*.cpp)
# train: the training run (window dataset, batches, the loop of dg-train and dg-bench train); the
# one layer that sees both the model (diffusion and below) and data. float32 only.
file(GLOB DG_TRAIN_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/train/*.cpp)

function(dg_configure_library target)
  target_include_directories(${target} PUBLIC ${CMAKE_SOURCE_DIR}/src ${HDF5_INCLUDE_DIRS})
  target_link_libraries(${target} PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX ${HDF5_C_LIBRARIES}
                        yaml-cpp PkgConfig::SNDFILE PkgConfig::SOXR PkgConfig::EBUR128 PkgConfig::FASTTEXT
                        dg_pocketsphinx PkgConfig::LIBZIP)
endfunction()

# The one library the programs and tests link (float32).
add_library(deepgesture STATIC ${DG_MODEL_SOURCES} ${DG_DATA_SOURCES} ${DG_EVAL_SOURCES} ${DG_TRAIN_SOURCES})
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
target_compile_definitions(dg_app_common PRIVATE DG_VERSION="${PROJECT_VERSION}")

file(GLOB DG_APPS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/apps/dg-*.cpp)
foreach(app_src ${DG_APPS})
  get_filename_component(app ${app_src} NAME_WE)
  file(GLOB _sub CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/apps/${app}/*.cpp)
  # wait_policy.c: OMP_WAIT_POLICY=PASSIVE unless set (see the file); linked into each program.
  add_executable(${app} ${app_src} ${_sub} ${CMAKE_SOURCE_DIR}/apps/common/wait_policy.c)
  target_link_libraries(${app} PRIVATE dg_app_common)
endforeach()
file(GLOB DG_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/*.cpp)
if(TARGET dg-bench)
  target_sources(dg-bench PRIVATE ${DG_BENCH_SOURCES})
  target_include_directories(dg-bench PRIVATE ${CMAKE_SOURCE_DIR}/bench)
  target_compile_definitions(dg-bench PRIVATE DG_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()

# ---- rendering (dg-render) ------------------------------------------------------
# src/render draws figures with Cairo and writes video with FFmpeg's libraries. Only this
# library, dg-render and dg-bench (its `render` benchmark) link them.
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavformat libavcodec libswscale libavutil)
file(GLOB DG_RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/render/*.cpp)
add_library(deepgesture_render STATIC ${DG_RENDER_SOURCES})
target_link_libraries(deepgesture_render PUBLIC deepgesture PRIVATE PkgConfig::CAIRO PkgConfig::FFMPEG)
foreach(app dg-render dg-bench)
  if(TARGET ${app})
    target_link_libraries(${app} PRIVATE deepgesture_render)
  endif()
endforeach()

# ---- data-parallel training over MPI (src/mpi; `mpirun -np N dg-train`) -----------
# On when Open MPI is installed (scripts/setup.sh installs it); off, the programs are the same
# single-process programs and refuse to run as several MPI processes.
find_package(MPI COMPONENTS C QUIET)
option(DG_MPI "Data-parallel training over MPI (dg-train and dg-bench train under mpirun)" ${MPI_C_FOUND})
if(DG_MPI)
  find_package(MPI REQUIRED COMPONENTS C)
  file(GLOB DG_MPI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/mpi/*.cpp)
  add_library(deepgesture_mpi STATIC ${DG_MPI_SOURCES})
  target_link_libraries(deepgesture_mpi PUBLIC deepgesture MPI::MPI_C)
  target_compile_definitions(deepgesture_mpi PUBLIC DG_HAVE_MPI=1)
  foreach(app dg-train dg-bench)
    if(TARGET ${app})
      target_link_libraries(${app} PRIVATE deepgesture_mpi)
    endif()
  endforeach()
endif()

# ---- tests -----------------------------------------------------------------------
if(DG_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DG_FUZZ)
  enable_testing()
  add_subdirectory(fuzz)
endif()
