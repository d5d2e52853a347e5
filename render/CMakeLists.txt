add_library(phasebench_render src/render.cpp src/postprocess.cpp)
add_library(phasebench::render ALIAS phasebench_render)
target_include_directories(phasebench_render PUBLIC include)
target_include_directories(phasebench_render PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(phasebench_render PUBLIC phasebench::core phasebench::simulate
  PRIVATE phasebench_warnings opencv_core opencv_imgproc)
# OpenCV's ximgproc (the joint bilateral filter) only in a plugin loaded on first use: its
# dependencies (GDAL, Poppler, dnn, ~100 libraries) would otherwise load with every command.
add_library(phasebench_denoise MODULE src/denoise_plugin.cpp)
target_include_directories(phasebench_denoise PRIVATE include ${OpenCV_INCLUDE_DIRS})
target_link_libraries(phasebench_denoise PRIVATE phasebench_warnings opencv_core opencv_ximgproc)
add_dependencies(phasebench_render phasebench_denoise)
target_compile_definitions(phasebench_render PRIVATE PHASEBENCH_SOURCE_DIR="${PHASEBENCH_SOURCE_DIR}")
