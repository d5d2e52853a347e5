# The leaderboard harness library (phasebench::bench) and the Google Benchmark suites.
add_library(phasebench_bench harness/src/stats.cpp harness/src/suite.cpp harness/src/scoring.cpp harness/src/runner.cpp
  harness/src/leaderboard.cpp harness/src/report_markdown.cpp harness/src/report_pictures.cpp harness/src/report_html.cpp
  harness/src/harness.cpp harness/src/regress.cpp)
add_library(phasebench::bench ALIAS phasebench_bench)
target_include_directories(phasebench_bench PUBLIC harness/include)
target_link_libraries(phasebench_bench PUBLIC phasebench::core phasebench::metrics phasebench::simulate phasebench::methods
  phasebench::reports PRIVATE phasebench_warnings)

if(NOT PHASEBENCH_BUILD_BENCHMARKS)
  return()
endif()
find_package(benchmark REQUIRED)
function(phasebench_bench name)
  add_executable(${name} ${ARGN} suites/bench_main.cpp)
  target_link_libraries(${name} PRIVATE phasebench::core phasebench::metrics phasebench::simulate
    benchmark::benchmark phasebench_warnings)
endfunction()
phasebench_bench(bench_metrics suites/bench_metrics.cpp)
phasebench_bench(bench_optics suites/bench_optics.cpp)
phasebench_bench(bench_imaging suites/bench_imaging.cpp)
target_link_libraries(bench_imaging PRIVATE PkgConfig::FFTW3)  # BM_FftR2c: the raw transform the imaging paths are measured against
target_compile_definitions(bench_imaging PRIVATE PHASEBENCH_SHARED_DATA="${PHASEBENCH_SHARED_DATA_DIR}"
  PHASEBENCH_SOURCE_DIR="${PHASEBENCH_SOURCE_DIR}")
phasebench_bench(bench_baseline suites/bench_baseline.cpp)
target_link_libraries(bench_baseline PRIVATE phasebench::baseline)
target_compile_definitions(bench_baseline PRIVATE PHASEBENCH_SHARED_DATA="${PHASEBENCH_SHARED_DATA_DIR}"
  PHASEBENCH_SOURCE_DIR="${PHASEBENCH_SOURCE_DIR}")
phasebench_bench(bench_sparse suites/bench_sparse.cpp)
target_link_libraries(bench_sparse PRIVATE phasebench::sparse)
target_compile_definitions(bench_sparse PRIVATE PHASEBENCH_SHARED_DATA="${PHASEBENCH_SHARED_DATA_DIR}"
  PHASEBENCH_SOURCE_DIR="${PHASEBENCH_SOURCE_DIR}")
phasebench_bench(bench_lista suites/bench_lista.cpp)
target_link_libraries(bench_lista PRIVATE phasebench::lista)
target_compile_definitions(bench_lista PRIVATE PHASEBENCH_SOURCE_DIR="${PHASEBENCH_SOURCE_DIR}")
phasebench_bench(bench_fcn suites/bench_fcn.cpp)
target_link_libraries(bench_fcn PRIVATE phasebench::fcn)
target_compile_options(bench_fcn PRIVATE ${TORCH_CXX_FLAGS_LIST} -Wno-restrict)

# Deterministic instruction counting: the hot kernels built from their sources alone (instr/instr_kernels.cpp).
set(PB ${PHASEBENCH_SOURCE_DIR})
add_executable(instr_kernels instr/instr_kernels.cpp
  ${PB}/core/src/image.cpp ${PB}/core/src/json_fields.cpp ${PB}/core/src/atomic_file.cpp ${PB}/core/src/parallel.cpp
  ${PB}/core/src/progress.cpp ${PB}/simulate/src/camera.cpp ${PB}/simulate/src/optics.cpp
  ${PB}/metrics/src/image_metrics.cpp ${PB}/methods/sparse/src/omp.cpp ${PB}/methods/lista/src/network.cpp
  ${PB}/core/src/npy.cpp ${PB}/core/src/sha256.cpp ${PB}/core/src/paths.cpp
  ${PB}/simulate/src/imaging.cpp ${PB}/simulate/src/psf_basis.cpp ${PB}/simulate/src/fft.cpp ${PB}/simulate/src/psi_map.cpp)
target_include_directories(instr_kernels PRIVATE ${PB}/core/include ${PB}/simulate/include ${PB}/metrics/include
  ${PB}/methods/sparse/include ${PB}/methods/lista/include)
target_link_libraries(instr_kernels PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json spdlog::spdlog OpenMP::OpenMP_CXX
  BLAS::BLAS PkgConfig::FFTW3)
target_compile_definitions(instr_kernels PRIVATE PHASEBENCH_CONFIG_DIR_DEFAULT="${PHASEBENCH_SOURCE_DIR}/configs"
  PHASEBENCH_SOURCE_DIR_DEFAULT="${PHASEBENCH_SOURCE_DIR}"
  PHASEBENCH_MODELS_DEFAULT="${PHASEBENCH_SOURCE_DIR}/models")

# Inputs for peer implementations of the imaging model (benchmark/peers/scipy_layers.py).
add_executable(export_imaging_case peers/export_imaging_case.cpp)
target_link_libraries(export_imaging_case PRIVATE phasebench::core phasebench::simulate phasebench_warnings)
target_compile_definitions(export_imaging_case PRIVATE PHASEBENCH_SHARED_DATA="${PHASEBENCH_SHARED_DATA_DIR}")
