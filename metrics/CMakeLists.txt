add_library(phasebench_metrics src/image_metrics.cpp src/depth_metrics.cpp src/classification.cpp src/texture.cpp)
add_library(phasebench::metrics ALIAS phasebench_metrics)
target_include_directories(phasebench_metrics PUBLIC include)
target_link_libraries(phasebench_metrics PUBLIC phasebench::core PRIVATE phasebench_warnings)
