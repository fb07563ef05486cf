file(GLOB RINGALIGN_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(ringalign ${RINGALIGN_APP_SOURCES})
target_compile_definitions(ringalign PRIVATE RINGALIGN_VERSION="${PROJECT_VERSION}")
set_target_properties(ringalign PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_link_libraries(ringalign PRIVATE ringalign_devices ringalign_export ringalign_core CLI11::CLI11)
# CLI11 is header-only and heavy: parse it once, not in every command's file
target_precompile_headers(ringalign PRIVATE <CLI/CLI.hpp>)
if(RINGALIGN_GUI)
  target_compile_definitions(ringalign PRIVATE RINGALIGN_WITH_GUI)
  target_link_libraries(ringalign PRIVATE ringalign_ui)
endif()
include(GNUInstallDirs)
install(TARGETS ringalign RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# ringalign(1), printed by the binary from the definition that parses its
# command line (`ringalign --man`), so the page cannot drift from --help.
set(man_page ${CMAKE_BINARY_DIR}/ringalign.1)
add_custom_command(
  OUTPUT ${man_page}.gz
  COMMAND $<TARGET_FILE:ringalign> --man > ${man_page}
  COMMAND gzip -9 -n -f -k ${man_page}
  DEPENDS ringalign
  COMMENT "Writing the man page ringalign(1)"
  VERBATIM)
add_custom_target(ringalign_man ALL DEPENDS ${man_page}.gz)
install(FILES ${man_page}.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
