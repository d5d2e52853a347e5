#!/usr/bin/python3
"""The plain SciPy peer of phasebench's linear coded-image model: one scipy.signal.fftconvolve per
occupied Psi bin and channel, cropped to the bin's bounding box plus the kernel margin, on the image
padded by reflection (numpy 'reflect' = reflect-101), with the same kernels
(benchmark/peers/export_imaging_case). Prints its time and its difference from phasebench's output.
  /usr/bin/python3 benchmark/peers/scipy_layers.py CASE_DIR [--threads N]
(Debian's python3-scipy; its FFT is single-threaded unless --threads is given to scipy.fft.)"""
import json, sys, time
import numpy as np
import scipy.fft
from scipy.signal import fftconvolve


def main(case, workers):
    rgb = np.load(f"{case}/rgb.npy")
    bins = np.load(f"{case}/bins.npy")
    kernels = np.load(f"{case}/kernels.npy")
    ours = np.load(f"{case}/linear.npy")
    H, W, _ = rgb.shape
    K = kernels.shape[-1]
    r = K // 2
    occupied = np.unique(bins)
    t0 = time.perf_counter()
    pad_rgb = np.pad(rgb, ((r, r), (r, r), (0, 0)), mode="reflect")
    pad_bins = np.pad(bins, ((r, r), (r, r)), mode="reflect")
    out = np.zeros((H, W, 3), np.float64)
    with scipy.fft.set_workers(workers):
        for b in occupied:
            ys, xs = np.nonzero(pad_bins == b)
            y0, y1, x0, x1 = ys.min(), ys.max() + 1, xs.min(), xs.max() + 1
            mask = (pad_bins[y0:y1, x0:x1] == b)
            for c in range(3):
                layer = pad_rgb[y0:y1, x0:x1, c] * mask
                full = fftconvolve(layer, kernels[b, c], mode="full")  # (h + K - 1) x (w + K - 1)
                # full[i, j] is the output at padded position (y0 + i - r, x0 + j - r); keep the frame.
                fy0, fx0 = y0 - r, x0 - r
                ty0, ty1 = max(fy0, r), min(fy0 + full.shape[0], r + H)
                tx0, tx1 = max(fx0, r), min(fx0 + full.shape[1], r + W)
                if ty1 > ty0 and tx1 > tx0:
                    out[ty0 - r:ty1 - r, tx0 - r:tx1 - r, c] += full[ty0 - fy0:ty1 - fy0, tx0 - fx0:tx1 - fx0]
    secs = time.perf_counter() - t0
    diff = np.abs(out - ours).max() / np.abs(out).max()
    info = json.load(open(f"{case}/case.json"))
    print(json.dumps({"case": case, "bins": int(len(occupied)), "scipy_seconds": secs, "scipy_workers": workers,
                      "phasebench_linear_seconds": info["phasebench_linear_seconds"],
                      "speedup": secs / info["phasebench_linear_seconds"], "max_relative_difference": float(diff)}))


if __name__ == "__main__":
    w = int(sys.argv[sys.argv.index("--threads") + 1]) if "--threads" in sys.argv else 1
    main(sys.argv[1], w)
