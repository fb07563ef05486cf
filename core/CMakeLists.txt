# core: pure C++ with Eigen, NLopt and nlohmann-json. No Qt, no ports.
file(GLOB RINGALIGN_DESIGN_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/resources/designs/*.json)
string(REPLACE ";" "|" design_file_list "${RINGALIGN_DESIGN_FILES}")
set(builtin_designs_cpp ${CMAKE_CURRENT_BINARY_DIR}/builtin_designs.cpp)
add_custom_command(
  OUTPUT ${builtin_designs_cpp}
  COMMAND ${CMAKE_COMMAND} "-DDESIGNS=${design_file_list}" -DOUTPUT=${builtin_designs_cpp}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_designs.cmake
  DEPENDS ${RINGALIGN_DESIGN_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed_designs.cmake
  COMMENT "Embedding resources/designs"
  VERBATIM)

file(GLOB RINGALIGN_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(ringalign_core STATIC ${RINGALIGN_CORE_SOURCES} ${builtin_designs_cpp})
target_include_directories(ringalign_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(ringalign_core PUBLIC Eigen3::Eigen ${NLOPT_LIBRARIES} nlohmann_json::nlohmann_json Threads::Threads)
set_source_files_properties(version.cpp PROPERTIES COMPILE_DEFINITIONS RINGALIGN_CORE_VERSION="${PROJECT_VERSION}")
# the drop-power inner loop of every study: let the compiler vectorise the per-ring sincos
set_source_files_properties(filter_response.cpp PROPERTIES COMPILE_OPTIONS "-O3")
