add_library(phasebench_render src/render.cpp src/postprocess.cpp)
add_library(phasebench::render ALIAS phasebench_render)
target_include_directories(phasebench_render PUBLIC include)
target_include_directories(phasebench_render PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(phasebench_render PUBLIC phasebench::core phasebench::simulate
  PRIVATE phasebench_warnings opencv_core opencv_imgproc opencv_ximgproc)
target_compile_definitions(phasebench_render PRIVATE PHASEBENCH_SOURCE_DIR="${PHASEBENCH_SOURCE_DIR}")
