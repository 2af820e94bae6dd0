# Finds victor's dependencies (all Debian packages) and lists the targets the
# INTERFACE library links. Shared by the build tree and victorConfig.cmake.
include(CMakeFindDependencyMacro)
find_dependency(Eigen3 3.4 NO_MODULE)
find_dependency(nlohmann_json 3.10)
find_dependency(ZLIB)
find_dependency(Threads)
find_dependency(OpenMP)

# utf8proc (libutf8proc-dev) and stb (libstb-dev) ship no CMake package: make imported targets.
if(NOT TARGET victor_deps::utf8proc)
  find_path(VICTOR_UTF8PROC_INCLUDE utf8proc.h REQUIRED)
  find_library(VICTOR_UTF8PROC_LIBRARY utf8proc REQUIRED)
  add_library(victor_deps::utf8proc UNKNOWN IMPORTED)
  set_target_properties(victor_deps::utf8proc PROPERTIES
    IMPORTED_LOCATION "${VICTOR_UTF8PROC_LIBRARY}" INTERFACE_INCLUDE_DIRECTORIES "${VICTOR_UTF8PROC_INCLUDE}")
endif()
if(NOT TARGET victor_deps::stb)
  find_path(VICTOR_STB_INCLUDE stb/stb_image.h REQUIRED)
  find_library(VICTOR_STB_LIBRARY stb REQUIRED)
  add_library(victor_deps::stb UNKNOWN IMPORTED)
  set_target_properties(victor_deps::stb PROPERTIES
    IMPORTED_LOCATION "${VICTOR_STB_LIBRARY}" INTERFACE_INCLUDE_DIRECTORIES "${VICTOR_STB_INCLUDE}")
endif()

set(VICTOR_DEPENDENCY_TARGETS Eigen3::Eigen nlohmann_json::nlohmann_json ZLIB::ZLIB Threads::Threads
    OpenMP::OpenMP_CXX victor_deps::utf8proc victor_deps::stb)
