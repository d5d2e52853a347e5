# External methods: any program speaking the command-line protocol.
add_library(phasebench_external src/methods.cpp)
add_library(phasebench::external ALIAS phasebench_external)
target_include_directories(phasebench_external PUBLIC include)
target_link_libraries(phasebench_external PUBLIC phasebench::method_api PRIVATE phasebench_warnings)
