# Groundwork: a Qt6 workbench for robot task planning with 3D-grounded vision-language models.
# pipeline/ is the GUI-free core, widgets/ the Qt6 + VTK views on it, app/ the executables.
cmake_minimum_required(VERSION 3.22)
project(Groundwork VERSION 0.1.0 LANGUAGES C CXX)  # C: VTK's MPI module needs it (docs/architecture.md)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_AUTOMOC ON)  # QtTest and widget classes use Q_OBJECT
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
# Optimised, with asserts kept and line tables for symbols (-g1: a backtrace or a profile names
# file and line; full -g made a compile take about 1.5 times the CPU time and an object six times
# the size). -DGW_DEBUG_INFO=-g gives gdb the locals back. -O3 goes only where it pays (the
# perception stages, GW_HOT_STAGES in pipeline/CMakeLists.txt); tests build at -O1
# (tests/CMakeLists.txt).
set(GW_DEBUG_INFO "-g1" CACHE STRING "Debug-info flag of the libraries and the executable (-g1 line tables, -g full)")
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O2 ${GW_DEBUG_INFO}" CACHE STRING "" FORCE)
find_program(GW_CCACHE ccache)
if(GW_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${GW_CCACHE})  # rebuilds after a clean or in a second tree
endif()

# Build time (docs/architecture.md): the libraries compile their sources in batches (CMake unity
# builds, see gw_unity_build below), and links go through LLVM's lld (Debian's lld,
# scripts/install-deps.sh) when it is installed: the ~90 executables with their debug info link
# several times faster than with GNU ld. GW_UNITY_BUILD=OFF compiles file by file (quicker when
# editing one file of a library over and over).
option(GW_UNITY_BUILD "Compile each library's sources in batches (CMake unity build)" ON)
set(GW_UNITY_BATCH_SIZE 8 CACHE STRING "Sources per batch of a unity build")
option(GW_FAST_LINKER "Link with lld when it is installed" ON)
if(GW_FAST_LINKER)
  include(CheckLinkerFlag)
  check_linker_flag(CXX "-fuse-ld=lld" GW_HAVE_LLD)
  if(GW_HAVE_LLD)
    add_link_options(-fuse-ld=lld)
  endif()
endif()
# Batches the sources of `target` (a library of several files). A file that cannot share a
# translation unit with the others of its library (its own compile definitions, macros that break
# the headers after it) is marked with SKIP_UNITY_BUILD_INCLUSION where the library is defined, with
# its reason; never for a name clash: two files' file-local helpers do not share a name (a helper
# both need lives once in a header: app/commands/options.h, core/qstring.h, core/text.h).
function(gw_unity_build target)
  if(GW_UNITY_BUILD)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON
                                               UNITY_BUILD_BATCH_SIZE ${GW_UNITY_BATCH_SIZE})
  endif()
endfunction()

option(GW_WARNINGS_AS_ERRORS "Treat compiler warnings as errors (CI turns this on)" OFF)
add_compile_options(-Wall -Wextra -Wpedantic)
if(GW_WARNINGS_AS_ERRORS)
  add_compile_options(-Werror)
endif()

# --- Dependencies, all from Debian's archive (scripts/install-deps.sh) -------------------------
# Qt6 first: PCL's VTK config otherwise defines the versionless Qt:: targets from Qt5.
find_package(Qt6 6.4 REQUIRED COMPONENTS Core Gui Widgets Test Charts WebSockets)
find_package(MPI COMPONENTS C)  # must precede PCL/VTK: VTK::mpi refers to MPI::MPI_C
find_package(PCL 1.13 REQUIRED COMPONENTS common io kdtree search filters segmentation
                                          sample_consensus features surface)
# PCL's targets drag Debian's Qt5 VTK module into every consumer; Groundwork is Qt6.
foreach(_pcl_target pcl_io pcl_surface)
  get_target_property(_pcl_libs ${_pcl_target} INTERFACE_LINK_LIBRARIES)
  list(FILTER _pcl_libs EXCLUDE REGEX "GUISupportQt|Qt5")
  set_property(TARGET ${_pcl_target} PROPERTY INTERFACE_LINK_LIBRARIES "${_pcl_libs}")
endforeach()

find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d aruco)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(yaml-cpp REQUIRED)  # ROS camera_info YAML
find_package(CURL REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)
find_package(orocos_kdl REQUIRED)
find_package(fcl 0.7 REQUIRED)  # the verifier's collision checks (pipeline/plan/collision.cpp)

enable_testing()

# libFuzzer targets (fuzz/, scripts/fuzz.sh): clang only; the sanitizers cover every library.
option(GW_FUZZ "Build the fuzz targets in fuzz/ with ASan and UBSan (clang only)" OFF)
if(GW_FUZZ AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  include(fuzz/sanitizers.cmake)
endif()

add_subdirectory(pipeline)
add_subdirectory(widgets)
add_subdirectory(app)
add_subdirectory(tests)
include(cmake/install.cmake)  # cmake --install and cpack -G DEB (docs/install.md)
if(GW_FUZZ AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_subdirectory(fuzz)
endif()
