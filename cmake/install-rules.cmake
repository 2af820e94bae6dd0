# Installs the headers and exports victor::victor for find_package(victor CONFIG).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(VICTOR_CMAKE_DIR "${CMAKE_INSTALL_DATADIR}/cmake/victor")

install(DIRECTORY include/ DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
install(TARGETS victor EXPORT victorTargets)
install(EXPORT victorTargets NAMESPACE victor:: DESTINATION "${VICTOR_CMAKE_DIR}")
write_basic_package_version_file("${PROJECT_BINARY_DIR}/victorConfigVersion.cmake"
  COMPATIBILITY SameMajorVersion ARCH_INDEPENDENT)
install(FILES cmake/victorConfig.cmake cmake/dependencies.cmake "${PROJECT_BINARY_DIR}/victorConfigVersion.cmake"
  DESTINATION "${VICTOR_CMAKE_DIR}")
