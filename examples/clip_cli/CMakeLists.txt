# victor-clip: tokenize, preprocess, embed images and texts, and score them with a CLIP checkpoint.
add_executable(victor-clip main.cpp)
target_link_libraries(victor-clip PRIVATE victor::victor)
