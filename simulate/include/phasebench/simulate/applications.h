#pragma once
// What the thesis does with an all-in-focus image and a depth map (Sec. 4.6.3, 5.6): refocusing
// with a DSLR-like shallow depth of field, and a coloured point cloud from the camera intrinsics.
#include <filesystem>

#include "phasebench/core/image.h"
#include "phasebench/simulate/camera.h"

namespace phasebench::simulate {

struct RefocusOptions {
  double focus_m = 1.0;        // the distance that stays sharp
  double f_number = 1.8;       // of the synthetic lens (same focal length as the camera)
  int layers = 32;             // depth layers, spaced evenly in blur-circle diameter
  double max_blur_px = 64;     // blur-circle diameters are capped here
};
// Thin-lens blur-circle diameter in pixels for an object at depth_m (inf allowed) when a lens of
// this focal length and f-number on the camera's sensor focuses at focus_m.
double blur_circle_px(const CameraConfig& camera, double f_number, double focus_m, double depth_m);
// Layered refocusing of linear RGB by depth (metres; non-finite or <= 0 means infinity): each
// layer is blurred by its uniform disc and composited far to near with its blurred coverage.
Image refocus(const Image& rgb_linear, const Image& depth_m, const CameraConfig& camera, const RefocusOptions& opt);

// Binary little-endian PLY of the pixels with finite depth: x right, y down, z forward (metres,
// camera frame, pinhole at the thin-lens image distance, principal point at the image centre),
// with 8-bit sRGB colour; `stride` subsamples. Written atomically. Returns the vertex count; a cloud
// with no vertex is a UsageError and writes nothing.
std::size_t write_point_cloud(const std::filesystem::path& path, const Image& rgb_linear, const Image& depth_m,
                              const CameraConfig& camera, int stride = 1, double max_depth_m = 1e3);

}  // namespace phasebench::simulate
