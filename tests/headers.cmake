# Self-contained headers: one generated translation unit per public header that includes only that
# header (opt-in with -DVICTOR_CHECK_HEADERS=ON; the dev preset turns it on).
option(VICTOR_CHECK_HEADERS "Compile every public header on its own" OFF)
if(VICTOR_CHECK_HEADERS)
  file(GLOB_RECURSE headers RELATIVE "${PROJECT_SOURCE_DIR}/include" CONFIGURE_DEPENDS
       "${PROJECT_SOURCE_DIR}/include/victor/*.hpp")
  set(surrogates "")
  foreach(header IN LISTS headers)
    string(MAKE_C_IDENTIFIER "${header}" name)
    set(tu "${CMAKE_CURRENT_BINARY_DIR}/headers/${name}.cpp")
    file(CONFIGURE OUTPUT "${tu}" CONTENT "#include <${header}>\n#include <${header}>  // include guard\n")
    list(APPEND surrogates "${tu}")
  endforeach()
  add_library(victor-header-check OBJECT ${surrogates})
  target_link_libraries(victor-header-check PRIVATE victor::victor)
endif()
