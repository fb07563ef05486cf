# Benchmarks: run by hand (or `cmake --build build --target bench`), never by ctest,
# and not part of the default build (the README's commands do not need them).
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
add_custom_target(bench)
foreach(src IN LISTS bench_sources)
  get_filename_component(name ${src} NAME_WE)
  if(name MATCHES "^bench_gui_" AND NOT RINGALIGN_GUI)
    continue()
  endif()
  add_executable(${name} EXCLUDE_FROM_ALL ${src})
  target_link_libraries(${name} PRIVATE ringalign_devices ringalign_core)
  if(name MATCHES "^bench_gui_")  # the window's plots, offscreen
    target_link_libraries(${name} PRIVATE ringalign_ui)
  endif()
  add_custom_command(TARGET bench POST_BUILD COMMAND ${CMAKE_COMMAND} -E env QT_QPA_PLATFORM=offscreen ${name} VERBATIM)
  add_dependencies(bench ${name})
endforeach()
