# ui: Qt Widgets + Qwt. Depends on devices and core; never blocks.
set(CMAKE_AUTOMOC ON)
set(CMAKE_AUTORCC ON)
file(GLOB RINGALIGN_UI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/*.hpp)
add_library(ringalign_ui STATIC ${RINGALIGN_UI_SOURCES} ${PROJECT_SOURCE_DIR}/resources/ringalign.qrc)
target_include_directories(ringalign_ui PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(ringalign_ui PRIVATE RINGALIGN_UI_VERSION="${PROJECT_VERSION}")
target_link_libraries(ringalign_ui PUBLIC ringalign_devices ringalign_export ringalign_core Qt5::Widgets Qt5::Svg PkgConfig::QWT)
