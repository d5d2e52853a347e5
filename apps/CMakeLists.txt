# The CLI, without LibTorch: what needs it (FCN methods, training) is the plugin libphasebench_torch.so,
# loaded on first use, so every other command starts in milliseconds.
add_executable(phasebench main.cpp cli_common.cpp cmd_metrics.cpp cmd_optics.cpp cmd_reproduce.cpp cmd_reproduce_imaging.cpp
  cmd_reproduce_tables.cpp cmd_simulate.cpp cmd_dataset.cpp cmd_sparse.cpp cmd_methods.cpp cmd_bench.cpp cmd_render.cpp
  cmd_train.cpp cmd_applications.cpp)
target_link_libraries(phasebench PRIVATE phasebench::core phasebench::metrics phasebench::simulate phasebench::reports
  phasebench::sparse phasebench::lista phasebench::methods phasebench::bench phasebench::render CLI11::CLI11 phasebench_warnings)
target_compile_definitions(phasebench PRIVATE PHASEBENCH_VERSION="${PROJECT_VERSION}")

add_library(phasebench_torch MODULE torch_plugin.cpp)
target_link_libraries(phasebench_torch PRIVATE phasebench::fcn phasebench::lista_train phasebench::methods phasebench_warnings)
target_compile_options(phasebench_torch PRIVATE ${TORCH_CXX_FLAGS_LIST})
add_dependencies(phasebench phasebench_torch)
