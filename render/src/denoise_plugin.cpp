// libphasebench_denoise.so: OpenCV's joint bilateral filter (opencv_ximgproc), loaded on first use by
// denoise_with_guides (render/src/postprocess.cpp). ximgproc links imgcodecs, dnn, calib3d and,
// through them, GDAL, Poppler and ~100 more libraries; linked into the CLI they cost every command
// 0.08 s to start (`phasebench --version` 0.02 -> 0.10 s), so only `render` loads them.
#include <opencv2/core.hpp>
#include <opencv2/ximgproc/edge_filter.hpp>

#include <cstdio>
#include <exception>
#include <stdexcept>

#include "phasebench/render/denoise_plugin.h"

extern "C" int phasebench_joint_bilateral(const phasebench::render::JointBilateralCall* call, char* error, int error_size) {
  try {
    const cv::Mat guide(call->height, call->width, CV_32FC3, const_cast<float*>(call->guide));
    const cv::Mat src(call->height, call->width, CV_32FC3, const_cast<float*>(call->src));
    cv::Mat dst(call->height, call->width, CV_32FC3, call->dst);  // the caller's buffer: written in place
    cv::ximgproc::jointBilateralFilter(guide, src, dst, call->diameter_px, call->sigma_guide, call->sigma_space_px, cv::BORDER_REFLECT);
    if (dst.data != reinterpret_cast<uchar*>(call->dst)) throw std::logic_error("the filter reallocated its output");
    return 0;
  } catch (const std::exception& e) {
    std::snprintf(error, std::size_t(error_size), "%s", e.what());
    return 1;
  }
}
