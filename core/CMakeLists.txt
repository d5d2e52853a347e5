add_library(phasebench_core
  src/image.cpp src/image_io.cpp src/json_fields.cpp src/progress.cpp src/atomic_file.cpp src/folder_lock.cpp src/sha256.cpp
  src/parallel.cpp src/memory.cpp src/npy.cpp src/shell.cpp src/paths.cpp src/plugin.cpp)
add_library(phasebench::core ALIAS phasebench_core)
target_include_directories(phasebench_core PUBLIC include)
target_link_libraries(phasebench_core
  PUBLIC nlohmann_json::nlohmann_json spdlog::spdlog OpenMP::OpenMP_CXX BLAS::BLAS
  PRIVATE OpenEXR::OpenEXR PNG::PNG JPEG::JPEG phasebench_warnings)
target_compile_definitions(phasebench_core PRIVATE PHASEBENCH_SOURCE_DIR_DEFAULT="${PHASEBENCH_SOURCE_DIR}"
  PHASEBENCH_PLUGIN_DIR_DEFAULT="${CMAKE_BINARY_DIR}/lib")
target_link_libraries(phasebench_core PRIVATE ${CMAKE_DL_LIBS})
