add_executable(phasebench main.cpp cli_common.cpp cmd_metrics.cpp cmd_optics.cpp cmd_reproduce.cpp cmd_reproduce_imaging.cpp cmd_reproduce_sparse.cpp cmd_simulate.cpp cmd_dataset.cpp cmd_sparse.cpp cmd_bench.cpp cmd_render.cpp cmd_lista.cpp cmd_reproduce_lista.cpp cmd_fcn.cpp)
target_link_libraries(phasebench PRIVATE phasebench::core phasebench::metrics phasebench::simulate phasebench::reports phasebench::sparse phasebench::bench phasebench::render phasebench::lista phasebench::lista_train phasebench::fcn
  CLI11::CLI11 phasebench_warnings)
target_compile_definitions(phasebench PRIVATE PHASEBENCH_VERSION="${PROJECT_VERSION}")
target_compile_options(phasebench PRIVATE ${TORCH_CXX_FLAGS_LIST} -Wno-restrict)
