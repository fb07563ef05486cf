# Designs are compiled into core (core/embed_designs.cmake); desktop files are installed here.
if(RINGALIGN_GUI)
  include(GNUInstallDirs)
  install(FILES io.github.ringalign.RingAlign.desktop DESTINATION ${CMAKE_INSTALL_DATADIR}/applications)
  install(FILES io.github.ringalign.RingAlign.metainfo.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/metainfo)
  # shared-mime-info: a file manager offers RingAlign for session files and journals
  install(FILES io.github.ringalign.RingAlign.mime.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/mime/packages
          RENAME io.github.ringalign.RingAlign.xml)
  install(FILES icons/io.github.ringalign.RingAlign.svg
          DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps)
endif()
