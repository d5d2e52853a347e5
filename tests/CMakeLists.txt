find_package(GTest REQUIRED)
include(GoogleTest)

function(phasebench_test name)
  cmake_parse_arguments(T "SLOW" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main phasebench_warnings)
  target_compile_definitions(${name} PRIVATE PHASEBENCH_SHARED_DATA="${PHASEBENCH_SHARED_DATA_DIR}"
    PHASEBENCH_SOURCE_DIR="${PHASEBENCH_SOURCE_DIR}" PHASEBENCH_BINARY="$<TARGET_FILE:phasebench>"
    # Bounds-checked operator[] in the tests' own code: an index past a vector's end fails loudly
    # instead of reading whatever lies beyond (a CI failure once came from exactly that).
    _GLIBCXX_ASSERTIONS)
  if(T_SLOW)
    gtest_discover_tests(${name} PROPERTIES LABELS "slow" TIMEOUT 1800 DISCOVERY_TIMEOUT 60)
  else()
    gtest_discover_tests(${name} PROPERTIES LABELS "fast" TIMEOUT 300 DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

phasebench_test(core_test SOURCES core/image_io_test.cpp core/json_fields_test.cpp core/util_test.cpp
  LIBS phasebench::core)
phasebench_test(metrics_test SOURCES metrics/image_metrics_test.cpp metrics/depth_metrics_test.cpp
  LIBS phasebench::metrics)
phasebench_test(optics_test SOURCES simulate/camera_test.cpp simulate/optics_test.cpp simulate/psfde_test.cpp
  simulate/imaging_test.cpp simulate/imaging_reference_test.cpp simulate/psf_basis_test.cpp simulate/sensor_test.cpp simulate/dataset_test.cpp simulate/applications_test.cpp
  LIBS phasebench::simulate)
phasebench_test(cli_test SOURCES apps/cli_test.cpp LIBS phasebench::core)
phasebench_test(hostile_input_test SOURCES apps/hostile_input_test.cpp LIBS phasebench::core)
add_dependencies(hostile_input_test phasebench)
phasebench_test(kill_resume_test SOURCES apps/kill_resume_test.cpp LIBS phasebench::core)
add_dependencies(kill_resume_test phasebench)
add_dependencies(cli_test phasebench)
phasebench_test(cli_slow_test SLOW SOURCES apps/cli_slow_test.cpp LIBS phasebench::core phasebench::metrics)
add_dependencies(cli_slow_test phasebench)
phasebench_test(workflow_test SLOW SOURCES apps/workflow_test.cpp LIBS phasebench::core)
add_dependencies(workflow_test phasebench)
phasebench_test(reports_test SOURCES reports/panels_test.cpp LIBS phasebench::reports)
phasebench_test(sparse_test SOURCES methods/omp_test.cpp methods/sparse_test.cpp LIBS phasebench::sparse phasebench::metrics)
phasebench_test(lista_test SOURCES methods/lista_test.cpp LIBS phasebench::lista phasebench::lista_train phasebench::metrics)
phasebench_test(registry_test SOURCES methods/registry_test.cpp LIBS phasebench::methods phasebench::simulate)
phasebench_test(wiener_test SOURCES methods/wiener_test.cpp methods/deconvolution_test.cpp LIBS phasebench::baseline phasebench::simulate)
add_dependencies(registry_test phasebench_torch)
phasebench_test(bench_test SOURCES benchmark/harness_test.cpp benchmark/scoring_test.cpp LIBS phasebench::bench)
add_dependencies(bench_test phasebench phasebench_torch instr_kernels)
target_compile_definitions(bench_test PRIVATE PHASEBENCH_INSTR_KERNELS="$<TARGET_FILE:instr_kernels>")
phasebench_test(render_test SOURCES render/render_test.cpp LIBS phasebench::render)
phasebench_test(render_postprocess_test SOURCES render/postprocess_test.cpp LIBS phasebench::render)
phasebench_test(fcn_test SOURCES methods/fcn_test.cpp LIBS phasebench::fcn phasebench::simulate OpenMP::OpenMP_CXX)
target_compile_options(fcn_test PRIVATE ${TORCH_CXX_FLAGS_LIST} -Wno-restrict)
