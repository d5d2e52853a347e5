# The FCN depth estimator with its differentiable optics layer: LibTorch throughout (training and
# inference share the network code).
add_library(phasebench_fcn src/optics_layer.cpp src/network.cpp src/train.cpp src/recipe.cpp src/evaluate.cpp src/methods.cpp)
add_library(phasebench::fcn ALIAS phasebench_fcn)
target_include_directories(phasebench_fcn PUBLIC include)
target_link_libraries(phasebench_fcn PUBLIC phasebench::core phasebench::simulate phasebench::metrics phasebench::method_api ${TORCH_LIBRARIES}
  PRIVATE phasebench::reports phasebench_warnings spdlog::spdlog Eigen3::Eigen)
target_compile_options(phasebench_fcn PRIVATE ${TORCH_CXX_FLAGS_LIST} -Wno-restrict)
target_compile_definitions(phasebench_fcn PRIVATE PHASEBENCH_MODELS_DEFAULT="${PHASEBENCH_SOURCE_DIR}/models")
