# Inference, fixed-point emulation and the restore plumbing: Eigen only.
add_library(phasebench_lista src/network.cpp src/restore.cpp src/fixed_point.cpp src/methods.cpp)
add_library(phasebench::lista ALIAS phasebench_lista)
target_include_directories(phasebench_lista PUBLIC include)
target_link_libraries(phasebench_lista PUBLIC phasebench::core phasebench::simulate phasebench::sparse phasebench::method_api Eigen3::Eigen
  PRIVATE phasebench_warnings OpenMP::OpenMP_CXX)
target_compile_definitions(phasebench_lista PRIVATE PHASEBENCH_MODELS_DEFAULT="${PHASEBENCH_SOURCE_DIR}/models")

# Training: the one target that links LibTorch (Debian's libtorch-dev).
add_library(phasebench_lista_train src/train.cpp)
add_library(phasebench::lista_train ALIAS phasebench_lista_train)
target_link_libraries(phasebench_lista_train PUBLIC phasebench::lista PRIVATE phasebench::reports ${TORCH_LIBRARIES}
  phasebench_warnings spdlog::spdlog)
# -Wno-restrict: GCC 12 false positive inside std::string concatenation (GCC bug 105329).
target_compile_options(phasebench_lista_train PRIVATE ${TORCH_CXX_FLAGS_LIST} -Wno-restrict)
