# Examples and command-line tools; the tests build and run them so they never rot.
foreach(dir IN ITEMS toy_world task_cli clip_cli readme rl)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt")
    add_subdirectory(${dir})
  endif()
endforeach()
