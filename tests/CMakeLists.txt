find_package(GTest REQUIRED)
include(GoogleTest)

# One gtest executable per layer; ctest sees every test case (labels: core, devices, cli, gui).
function(ringalign_gtest name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest_main ringalign_devices ringalign_core)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cli)
  target_compile_definitions(${name} PRIVATE
    RINGALIGN_BINARY="$<TARGET_FILE:ringalign>"
    RINGALIGN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    # Debian's python3-h5py is installed for the system interpreter, not for one earlier on PATH
    RINGALIGN_SYSTEM_PYTHON="/usr/bin/python3")
  if(RINGALIGN_SANITIZE)
    # The sanitizer build optimises the code under test (-O1) but not the test
    # sources: they only call it, and their gtest and json templates are most
    # of that build's compile time.
    target_compile_options(${name} PRIVATE -O0)
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

file(GLOB unit_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp)
ringalign_gtest(ringalign_unit_tests core ${unit_sources})

file(GLOB devices_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/devices/*.cpp)
if(devices_sources)
  ringalign_gtest(ringalign_device_tests devices ${devices_sources})
  add_dependencies(ringalign_device_tests ringalign)  # fault and align tests run `ringalign emulate` / `align`
endif()

file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
if(cli_sources)
  ringalign_gtest(ringalign_cli_tests cli ${cli_sources})
  add_dependencies(ringalign_cli_tests ringalign)
endif()

if(RINGALIGN_GUI)
  add_subdirectory(gui)
endif()

# The .deb and the files it ships (label packaging): needs the window, so only with the GUI.
if(RINGALIGN_GUI)
  add_test(NAME packaging.deb COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/packaging/check-deb.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(packaging.deb PROPERTIES LABELS packaging TIMEOUT 300)
endif()

add_subdirectory(bench)
add_subdirectory(firmware)
if(RINGALIGN_FUZZ)
  add_subdirectory(fuzz)
endif()
