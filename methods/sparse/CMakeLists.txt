add_library(phasebench_sparse src/omp.cpp src/ksvd.cpp src/patches.cpp src/dictionary.cpp src/multifocus.cpp
  src/edof.cpp src/decoder.cpp src/depth.cpp src/methods.cpp)
add_library(phasebench::sparse ALIAS phasebench_sparse)
target_include_directories(phasebench_sparse PUBLIC include)
target_link_libraries(phasebench_sparse PUBLIC phasebench::core phasebench::simulate phasebench::method_api Eigen3::Eigen
  PRIVATE phasebench_warnings OpenMP::OpenMP_CXX opencv_core opencv_imgproc)
target_include_directories(phasebench_sparse PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(phasebench_sparse PRIVATE PHASEBENCH_MODELS_DEFAULT="${PHASEBENCH_SOURCE_DIR}/models")
