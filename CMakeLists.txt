cmake_minimum_required(VERSION 3.18)
# Line tables (-g1) rather than full debug info: enough for a backtrace with
# files and lines, and the build takes about 40 % less time (nlohmann::json and
# gtest templates make full DWARF expensive). Set before project() so a
# user's -DCMAKE_CXX_FLAGS_RELWITHDEBINFO=... still wins.
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O2 -g1 -DNDEBUG" CACHE STRING "Flags for RelWithDebInfo builds")
set(CMAKE_C_FLAGS_RELWITHDEBINFO "-O2 -g1 -DNDEBUG" CACHE STRING "Flags for RelWithDebInfo builds")
project(RingAlign VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Automatic resonance alignment of high-order microring filters")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(RINGALIGN_GUI "Build the Qt desktop application (ui/ and GUI tests)" ON)
option(RINGALIGN_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(RINGALIGN_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(RINGALIGN_TESTS "Build the tests" ON)

add_compile_options(-Wall -Wextra)
if(RINGALIGN_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(NLopt CONFIG REQUIRED)
find_package(nlohmann_json 3.2 REQUIRED)
find_package(CLI11 2.1 CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SERIALPORT REQUIRED IMPORTED_TARGET libserialport)
if(RINGALIGN_GUI)
  find_package(Qt5 5.11 REQUIRED COMPONENTS Core Gui Widgets Svg Test)
  pkg_check_modules(QWT REQUIRED IMPORTED_TARGET Qt5Qwt6)
endif()

add_subdirectory(resources)
add_subdirectory(core)
add_subdirectory(devices)
add_subdirectory(export)
if(RINGALIGN_GUI)
  add_subdirectory(ui)
endif()
add_subdirectory(app)

if(RINGALIGN_FUZZ)
  # libFuzzer (tests/fuzz): coverage and sanitizers in the libraries whose parsers the fuzzers drive.
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "RINGALIGN_FUZZ needs clang: CC=clang CXX=clang++ cmake ...")
  endif()
  foreach(library ringalign_core ringalign_devices)
    target_compile_options(${library} PRIVATE -fsanitize=fuzzer-no-link,address,undefined
                                              -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
    target_link_options(${library} INTERFACE -fsanitize=address,undefined)
  endforeach()
endif()

if(RINGALIGN_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

include(packaging/CPackConfig.cmake OPTIONAL)
