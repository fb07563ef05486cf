# CPack: a Debian package of the desktop application (`cpack -G DEB` in the build directory).
# Runtime Depends come from the binary's shared libraries (dpkg-shlibdeps): Qt 5, Qwt,
# NLopt, libserialport, HDF5 and the C++ runtime, with the versions this build was linked against.
set(CPACK_PACKAGE_NAME "ringalign")
set(CPACK_PACKAGE_VENDOR "RingAlign")
set(CPACK_PACKAGE_CONTACT "RingAlign maintainers <ringalign@users.noreply.github.com>")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_DESCRIPTION "RingAlign tunes the heaters of a series-coupled microring filter from the \
drop-port photodetector alone until its passband is flat and centred on a reference wavelength. It drives a \
probe-station controller board and a tunable laser over serial ports, or simulated chips, from a Qt desktop \
window or the command line.")
set(CPACK_PACKAGE_INSTALL_DIRECTORY "ringalign")
set(CPACK_PACKAGING_INSTALL_PREFIX "/usr")
set(CPACK_STRIP_FILES ON)
set(CPACK_GENERATOR "DEB")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION "science")
set(CPACK_DEBIAN_PACKAGE_PRIORITY "optional")
set(CPACK_DEBIAN_PACKAGE_HOMEPAGE "https://github.com/ringalign/ringalign")
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# The SVG image plugin draws the icon; it is loaded at run time, not linked.
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libqt5svg5")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "hicolor-icon-theme")
# What reads `ringalign export --hdf5` files back: h5py, and h5dump / h5ls.
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "python3-h5py, hdf5-tools")
include(CPack)
