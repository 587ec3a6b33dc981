cmake_minimum_required(VERSION 3.22)
project(sag LANGUAGES CXX VERSION 0.1.0)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
add_compile_options(-Wall -Wextra -Wpedantic -Wno-deprecated-declarations)

option(SAG_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SAG_BUILD_BENCH "Build the Google Benchmark programs" ON)
# The libFuzzer build of tests/fuzz (clang only; scripts/fuzz.sh configures it in its own folder).
option(SAG_FUZZ "Build the libFuzzer targets, everything with -fsanitize=fuzzer-no-link,address,undefined" OFF)
if(SAG_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SAG_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -D_GLIBCXX_ASSERTIONS)
  add_link_options(-fsanitize=address,undefined)
endif()

# The AddressSanitizer + UndefinedBehaviorSanitizer build of everything (scripts/sanitize.sh configures it in its
# own folder): any report aborts the process, so a test that triggers one fails.
option(SAG_SANITIZE "Build everything with -fsanitize=address,undefined" OFF)
if(SAG_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer
                      -D_GLIBCXX_ASSERTIONS)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(mujoco REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(tinyxml2 REQUIRED)  # behaviour-tree XML
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
# PCL (depth segmentation) through pkg-config: Debian's PCLConfig.cmake pulls in VTK, whose config fails without MPI.
pkg_check_modules(PCL REQUIRED IMPORTED_TARGET pcl_common pcl_sample_consensus pcl_segmentation)
# The interactive viewer (`sag view`) needs GLFW (Debian: libglfw3-dev); without it sag is built without the viewer.
find_package(glfw3 QUIET)
if(NOT glfw3_FOUND)
  pkg_check_modules(GLFW3 QUIET IMPORTED_TARGET glfw3)
endif()

# Where the models and configs live; compiled in so that `sag` runs from any folder.
set(SAG_SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")

# The robot's computer (src/robot/, with src/common/): a library a real robot or another simulator links without
# sim/ or app/ (tests/CMakeLists.txt checks both its includes and its symbols).
file(GLOB_RECURSE SAG_ROBOT_SOURCES CONFIGURE_DEPENDS src/common/*.cpp src/robot/*.cpp)
add_library(sag_robot STATIC ${SAG_ROBOT_SOURCES})
target_include_directories(sag_robot PUBLIC src)
target_compile_definitions(sag_robot PUBLIC SAG_SOURCE_DIR="${SAG_SOURCE_DIR}")
target_link_libraries(sag_robot PUBLIC mujoco::mujoco Eigen3::Eigen yaml-cpp
  nlohmann_json::nlohmann_json tinyxml2::tinyxml2 ${OpenCV_LIBS} PkgConfig::PCL)

# Simulation: the MuJoCo world, sensors, renderer, scripted actors.
file(GLOB_RECURSE SAG_SIM_SOURCES CONFIGURE_DEPENDS src/sim/*.cpp)
add_library(sag_sim STATIC ${SAG_SIM_SOURCES})
# EGL and OSMesa are dlopen()ed by the renderer (see renderer.cpp: MuJoCo binds GL functions once per
# process); these targets bring their headers, and --as-needed drops the unused link entries.
# libpng: run.mcap's depth PNGs (sim/image_files.cpp).
pkg_check_modules(PNG REQUIRED IMPORTED_TARGET libpng)
target_link_libraries(sag_sim PUBLIC sag_robot OpenGL::EGL OpenGL::OpenGL PkgConfig::OSMESA PkgConfig::PNG
                      Threads::Threads)

# MCAP logs (src/mcap/): chunks compressed with zstd or LZ4 frames, CRC-32 from zlib. ZLIB_PC, not ZLIB: FindZLIB's
# variables are left to whoever calls find_package(ZLIB).
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
pkg_check_modules(ZLIB_PC REQUIRED IMPORTED_TARGET zlib)
file(GLOB SAG_MCAP_SOURCES CONFIGURE_DEPENDS src/mcap/*.cpp)
add_library(sag_mcap STATIC ${SAG_MCAP_SOURCES})
target_include_directories(sag_mcap PUBLIC src)
target_link_libraries(sag_mcap PRIVATE PkgConfig::ZSTD PkgConfig::LZ4 PkgConfig::ZLIB_PC)

# The application layer (everything of the CLI but main) and the CLI itself.
file(GLOB SAG_APP_SOURCES CONFIGURE_DEPENDS src/app/*.cpp)
list(FILTER SAG_APP_SOURCES EXCLUDE REGEX ".*/(main|viewer|viewer_draw|viewer_none)\\.cpp$")
add_library(sag_app STATIC ${SAG_APP_SOURCES})
target_link_libraries(sag_app PUBLIC sag_sim sag_mcap CLI11::CLI11)
# The viewer: its GLFW window (libGL through GLX) is opened only by `sag view`; MuJoCo binds GL to it there.
if(TARGET glfw)
  target_sources(sag_app PRIVATE src/app/viewer.cpp src/app/viewer_draw.cpp)
  target_link_libraries(sag_app PRIVATE glfw)
  message(STATUS "sag view: with GLFW ${glfw3_VERSION}")
elseif(TARGET PkgConfig::GLFW3)
  target_sources(sag_app PRIVATE src/app/viewer.cpp src/app/viewer_draw.cpp)
  target_link_libraries(sag_app PRIVATE PkgConfig::GLFW3)
  message(STATUS "sag view: with GLFW ${GLFW3_VERSION} (pkg-config)")
else()
  target_sources(sag_app PRIVATE src/app/viewer_none.cpp)
  message(STATUS "sag view: GLFW not found (libglfw3-dev), sag is built without the viewer")
endif()
add_executable(sag src/app/main.cpp)
target_link_libraries(sag PRIVATE sag_app)

if(SAG_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SAG_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(SAG_BUILD_BENCH)
  add_subdirectory(bench)
endif()
