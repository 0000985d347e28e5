cmake_minimum_required(VERSION 3.25)
# C is enabled because Debian's PCL config pulls in VTK, whose MPI lookup needs it.
project(pickcell VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(PICKCELL_BUILD_TESTS "Build unit tests and benchmarks" ON)
option(PICKCELL_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)

# The libFuzzer build (clang only; see tests/fuzz/README.md): every library is
# built with coverage and the sanitizers, and only the libraries and the fuzz
# targets are built, no tests or benchmarks.
option(PICKCELL_FUZZ "Build the libFuzzer targets in tests/fuzz (clang)" OFF)
if(PICKCELL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "PICKCELL_FUZZ needs clang (CC=clang-14 CXX=clang++-14)")
  endif()
  set(PICKCELL_BUILD_TESTS OFF CACHE BOOL "" FORCE)
  # A UB report must stop the run, so that libFuzzer keeps the input.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

if(PICKCELL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# Under ASan, Eigen stops trusting glibc's 16-byte malloc alignment and frees
# its aligned vectors by its own offset scheme (Memory.h, __SANITIZE_ADDRESS__).
# Debian's PCL is built without ASan and allocates the same point vectors with
# plain malloc, so a cloud that PCL fills and our code frees would be freed
# the wrong way. Keep Eigen's release-build choice in the sanitized builds.
if(PICKCELL_SANITIZE OR PICKCELL_FUZZ)
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
# Only the PCL modules we use: common (types), io (PCD/PLY), surface (ConcaveHull reference).
find_package(PCL 1.13 REQUIRED COMPONENTS common io surface search kdtree segmentation)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)

# Warnings are for our own targets only; third-party headers come in as SYSTEM.
add_library(pickcell_warnings INTERFACE)
target_compile_options(pickcell_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)

# The include direction is enforced by the link graph: each folder exposes
# include/pickcell/<folder>/ and only the libraries it links can be reached.
#   core    -> (Eigen, OpenCV, PCL)
#   drivers -> core
#   db      -> core
#   server  -> core, drivers, db
add_subdirectory(core)
add_subdirectory(drivers)
add_subdirectory(db)
add_subdirectory(server)

if(PICKCELL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PICKCELL_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
