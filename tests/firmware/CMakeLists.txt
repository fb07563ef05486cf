# The Due firmware cannot be built here (no Arduino SAM core), but it must not
# rot: type-check the real sketch against the declarations-only Arduino shim.
# Included from tests/CMakeLists.txt with add_subdirectory(firmware).
get_filename_component(ringalign_firmware_dir ${CMAKE_CURRENT_SOURCE_DIR}/../../devices/firmware ABSOLUTE)

add_test(NAME firmware_due_compile_host
         COMMAND ${CMAKE_COMMAND} -E env CXX=${CMAKE_CXX_COMPILER}
                 sh ${ringalign_firmware_dir}/check-compile.sh --host)
set_tests_properties(firmware_due_compile_host PROPERTIES LABELS firmware)

# With the ARM cross compiler installed (gcc-arm-none-eabi, not in
# install-deps.sh: ~450 MB), also for the Due's Cortex-M3 with the core's flags.
find_program(RINGALIGN_ARM_CXX arm-none-eabi-g++)
if(RINGALIGN_ARM_CXX)
  add_test(NAME firmware_due_compile_cross
           COMMAND sh ${ringalign_firmware_dir}/check-compile.sh --cross)
  set_tests_properties(firmware_due_compile_cross PROPERTIES LABELS firmware)
endif()
