add_library(phasebench_simulate src/camera.cpp src/optics.cpp src/psfde.cpp
  src/psi_map.cpp src/fft.cpp src/imaging.cpp src/psf_basis.cpp src/sensor.cpp src/capture.cpp src/dataset.cpp src/applications.cpp)
add_library(phasebench::simulate ALIAS phasebench_simulate)
target_include_directories(phasebench_simulate PUBLIC include)
target_link_libraries(phasebench_simulate PUBLIC phasebench::core Eigen3::Eigen
  PRIVATE phasebench_warnings PkgConfig::FFTW3 ${FFTW3F_THREADS_LIB} opencv_core opencv_imgproc)
target_include_directories(phasebench_simulate PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(phasebench_simulate PRIVATE PHASEBENCH_CONFIG_DIR_DEFAULT="${PHASEBENCH_SOURCE_DIR}/configs"
  PHASEBENCH_SHARED_DATA_DEFAULT="${PHASEBENCH_SHARED_DATA_DIR}")
