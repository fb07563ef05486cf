# GUI tests (Qt Test) run offscreen.
file(GLOB gui_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
set(CMAKE_AUTOMOC ON)
foreach(src IN LISTS gui_sources)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ringalign_ui Qt5::Test)
  target_compile_definitions(${name} PRIVATE RINGALIGN_BINARY="$<TARGET_FILE:ringalign>"
                                            RINGALIGN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(${name} ringalign)
  add_test(NAME gui.${name} COMMAND ${name})
  set_tests_properties(gui.${name} PROPERTIES LABELS gui ENVIRONMENT "QT_QPA_PLATFORM=offscreen" TIMEOUT 300)
endforeach()
