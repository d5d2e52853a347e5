#pragma once
// The interface of libphasebench_denoise.so (render/src/denoise_plugin.cpp), loaded with plugin_symbol().
namespace phasebench::render {
constexpr const char* kDenoisePlugin = "phasebench_denoise";
constexpr const char* kJointBilateralSymbol = "phasebench_joint_bilateral";
// Interleaved 3-channel float images of one size (row-major, no padding).
struct JointBilateralCall {
  const float* guide;
  const float* src;
  float* dst;
  int width, height, diameter_px;
  double sigma_guide, sigma_space_px;
};
// 0 on success; otherwise 1 with the reason in `error`.
using JointBilateralFn = int (*)(const JointBilateralCall* call, char* error, int error_size);
}  // namespace phasebench::render
