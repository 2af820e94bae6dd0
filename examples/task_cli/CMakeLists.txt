# victor-task: decompose instructions, validate LLM output, render the prompt, and the core demo.
add_executable(victor-task main.cpp)
target_link_libraries(victor-task PRIVATE victor::victor)
target_include_directories(victor-task PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/..")
