# methods/: the method interface and registry (method/), one folder per family, and builtin.cpp,
# the list of built-in families (phasebench::methods, what the CLI and the harness link).
add_library(phasebench_method_api method/src/method.cpp method/src/registry.cpp)
add_library(phasebench::method_api ALIAS phasebench_method_api)
target_include_directories(phasebench_method_api PUBLIC method/include)
target_link_libraries(phasebench_method_api PUBLIC phasebench::core phasebench::simulate PRIVATE phasebench_warnings spdlog::spdlog)

add_subdirectory(baseline)
add_subdirectory(sparse)
add_subdirectory(lista)
add_subdirectory(external)
add_subdirectory(fcn)

add_library(phasebench_methods builtin.cpp)
add_library(phasebench::methods ALIAS phasebench_methods)
target_link_libraries(phasebench_methods PUBLIC phasebench::method_api
  PRIVATE phasebench::baseline phasebench::sparse phasebench::lista phasebench::external phasebench_warnings)
