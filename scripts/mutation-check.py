#!/usr/bin/env python3
"""Mutation check: plants representative bugs, one at a time, in copies of hot files, rebuilds the
library, and fails when a mutant survives the fast tests that should catch it (issue "Tests that
can fail"). Uses the release build tree (libraries are shared, so only the mutated library is
rebuilt; the test binaries are not relinked). Every file is restored and the library rebuilt at the
end, also on failure or interruption.

  scripts/mutation-check.py            all mutants
  scripts/mutation-check.py NAME ...   only these
Add a mutant to MUTANTS whenever a bug is found that no test caught."""
import os, subprocess, sys, time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BUILD = os.path.join(ROOT, "build", "release")
T = os.path.join(BUILD, "tests")

# name, file, original snippet (must occur exactly once), mutated snippet, library target, tests that must fail
MUTANTS = [
    ("occlusion-alpha-direction", "simulate/src/imaging.cpp",
     "if (occl) cumulative[d] = cv.bin[s] <= bin ? 1.0f : 0.0f;", "if (occl) cumulative[d] = cv.bin[s] >= bin ? 1.0f : 0.0f;",
     "phasebench_simulate", [("optics_test", "ImagingReference.*")]),
    ("tiles-cumulative-not-accumulated", "simulate/src/imaging.cpp",
     "for (std::size_t j = 0; j < ns; ++j) cum[j] += mask[j];", "for (std::size_t j = 0; j < ns; ++j) cum[j] = mask[j];",
     "phasebench_simulate", [("optics_test", "ImagingReference.*")]),
    ("occlusion-front-bin-not-occluding", "simulate/src/imaging.cpp",
     "o[j] = value[j] + (1.0f - std::clamp(ba[j], 0.0f, 1.0f)) * o[j];", "o[j] = value[j] + o[j];",
     "phasebench_simulate", [("optics_test", "ImagingReference.*")]),
    ("lowrank-component-flipped", "simulate/src/psf_basis.cpp",
     "re[std::size_t((dy + ny) % ny) * nx + std::size_t((dx + nx) % nx)]", "re[std::size_t((dy + ny) % ny) * nx + std::size_t((nx - dx) % nx)]",
     "phasebench_simulate", [("optics_test", "PsfBasis.*")]),
    ("lowrank-rank-one-short", "simulate/src/psf_basis.cpp",
     "    rank_[std::size_t(c)] = K;", "    rank_[std::size_t(c)] = std::max(1, K - 1);",
     "phasebench_simulate", [("optics_test", "PsfBasis.*")]),
    ("lowrank-tile-window-shifted", "simulate/src/imaging.cpp",
     "std::copy_n(ws->real() + std::size_t(y + R) * nx + R, tw,", "std::copy_n(ws->real() + std::size_t(y + R) * nx + R + 1, tw,",
     "phasebench_simulate", [("optics_test", "PsfBasis.Tiled*")]),
    ("continuous-psi-weights-wrong", "simulate/src/catmull_rom.h",
     "  w[1] = (u * u * (3 * u - 5) + 2) / 2;", "  w[1] = (u * u * (3 * u - 5) + 2) / 3;",
     "phasebench_simulate", [("optics_test", "PsfBasis.*")]),
    ("fft-kernel-flipped", "simulate/src/imaging.cpp",
     "const int x = (dx + ws.nx()) % ws.nx(), y = (dy + ws.ny()) % ws.ny();",
     "const int x = (-dx + ws.nx()) % ws.nx(), y = (-dy + ws.ny()) % ws.ny();",
     "phasebench_simulate", [("optics_test", "ImagingReference.*")]),
    ("spectrum-product-conjugated", "simulate/src/imaging.cpp",
     "a[2 * i + 1] += xr * hi + xi * hr;", "a[2 * i + 1] += xr * hi - xi * hr;",
     "phasebench_simulate", [("optics_test", "ImagingReference.*")]),
    ("fft-kernel-transposed", "simulate/src/imaging.cpp",
     "re[std::size_t(y) * ws.nx() + x] = float(k.at(dx + r, dy + r));", "re[std::size_t(y) * ws.nx() + x] = float(k.at(dy + r, dx + r));",
     "phasebench_simulate", [("optics_test", "ImagingReference.*")]),
    ("direct-convolution-is-correlation", "simulate/src/imaging.cpp",
     "const float* src = row - dx;", "const float* src = row + dx;",
     "phasebench_simulate", [("optics_test", "ImagingReference.*")]),
    ("scatter-flipped", "simulate/src/imaging.cpp",
     "kr.v.data() + std::size_t(dy + r) * kr.size + (dx0 + r)", "kr.v.data() + std::size_t(r - dy) * kr.size + (dx0 + r)",
     "phasebench_simulate", [("optics_test", "ImagingReference.*")]),
    ("defocus-sign-in-hankel-path", "simulate/src/optics.cpp",
     "const double ph = sc * (psi * r * r + zernike_phase_ref(r, 0)) + mc * mask_phase_ref(r);",
     "const double ph = sc * (-psi * r * r + zernike_phase_ref(r, 0)) + mc * mask_phase_ref(r);",
     "phasebench_simulate", [("optics_test", "Optics.HankelPsfEqualsBruteForcePupilQuadrature")]),
    ("hankel-cache-ignores-nodes", "simulate/src/optics.cpp",
     "key.append(reinterpret_cast<const char*>(nodes.rho.data()), nodes.rho.size() * sizeof(double));\n"
     "  key.append(reinterpret_cast<const char*>(nodes.weight.data()), nodes.weight.size() * sizeof(double));",
     "key.append(std::to_string(nodes.rho.size()));",
     "phasebench_simulate", [("optics_test", "Optics.HankelPsfEqualsBruteForcePupilQuadrature")]),
    ("cholesky-pivot-sign", "methods/sparse/src/omp.cpp",
     "const double pivot = 1.0 - ws.w.head(n).squaredNorm();", "const double pivot = 1.0 + ws.w.head(n).squaredNorm();",
     "phasebench_sparse", [("sparse_test", "BatchOmp.*")]),
    ("ssim-c1-constant", "metrics/src/image_metrics.cpp",
     "const double C1 = (opt.k1 * opt.data_range) * (opt.k1 * opt.data_range);",
     "const double C1 = (opt.k2 * opt.data_range) * (opt.k1 * opt.data_range);",
     "phasebench_metrics", [("metrics_test", "Ssim.*")]),
    ("bayer-phase-rggb", "simulate/src/sensor.cpp",
     "{0, 1, 1, 2},  // RGGB", "{1, 0, 2, 1},  // RGGB",
     "phasebench_simulate", [("optics_test", "Sensor.*")]),
    ("mape-relative-to-estimate", "metrics/src/depth_metrics.cpp",
     "rel += std::fabs(p - g) / g;", "rel += std::fabs(p - g) / p;",
     "phasebench_metrics", [("metrics_test", "DepthMetrics.*")]),
    ("psi-class-rounding", "metrics/src/classification.cpp",
     "return std::clamp(int(std::lround((psi - first) / step)), 0, count - 1);",
     "return std::clamp(int(std::floor((psi - first) / step)), 0, count - 1);",
     "phasebench_metrics", [("metrics_test", "Confusion.*")]),
    ("patch-paired-with-the-other-turn", "simulate/src/dataset.cpp",
     "clean_index.push_back(std::int32_t(j * std::size_t(s.rotations) + std::size_t(qi)));",
     "clean_index.push_back(std::int32_t(j * std::size_t(s.rotations) + std::size_t((qi + 1) % s.rotations)));",
     "phasebench_simulate", [("optics_test", "Dataset.Patches*")]),
    ("patch-paired-with-another-place", "simulate/src/dataset.cpp",
     "clean_index.push_back(std::int32_t(j * std::size_t(s.rotations) + std::size_t(qi)));",
     "clean_index.push_back(std::int32_t((j ^ 1) * std::size_t(s.rotations) + std::size_t(qi)));",
     "phasebench_simulate", [("optics_test", "Dataset.Patches*")]),
    ("decoder-cross-terms-dropped", "methods/sparse/src/decoder.cpp",
     "for (int b = 0; b < z.count[i]; ++b) aat(ja, z.atom[k0 + b]) += ca * z.coef[k0 + b];", "aat(ja, ja) += ca * ca;",
     "phasebench_sparse", [("sparse_test", "Decoder.*")]),
    ("decoder-column-of-the-wrong-atom", "methods/sparse/src/edof.cpp",
     "col.noalias() += z.coef[k] * dec->col(z.atom[k]);", "col.noalias() += z.coef[k] * dec->col(coder.columns[z.atom[k]].atom);",
     "phasebench_sparse", [("sparse_test", "Decoder.*")]),
    ("predicted-dc-sign-flipped", "methods/sparse/src/edof.cpp",
     "col.segment(c * pp, pp).array() -= (z.coef[k] / m.norm) * m.dc_shift[std::size_t(c)];",
     "col.segment(c * pp, pp).array() += (z.coef[k] / m.norm) * m.dc_shift[std::size_t(c)];",
     "phasebench_sparse", [("sparse_test", "Edof.PredictedDc*")]),
    ("predicted-dc-learned-shift-dropped", "methods/sparse/src/multifocus.cpp",
     "mosaic_dc(c, a) + (shifts.empty() ? 0.0 : shifts[j](c, a));", "mosaic_dc(c, a);",
     "phasebench_sparse", [("sparse_test", "MultiFocus.PredictedDc*")]),
    ("edof-oracle-dc-ignored", "methods/sparse/src/edof.cpp",
     "if (oracle_dc) dc = true_dc;", "if (false) dc = true_dc;",
     "phasebench_sparse", [("sparse_test", "Edof.Oracle*")]),
    ("edof-oracle-codes-one-atom", "methods/sparse/src/edof.cpp",
     "sharp_omp.max_atoms = opt.max_atoms;", "sharp_omp.max_atoms = 1;",
     "phasebench_sparse", [("sparse_test", "Edof.Oracle*")]),
    ("dc-backprojection-step-ignored", "methods/sparse/src/edof.cpp",
     "for (int c = 0; c < 3; ++c) mean[i][std::size_t(c)] = n[c] ? opt.dc_step * m[c] / n[c] : 0.0;",
     "for (int c = 0; c < 3; ++c) mean[i][std::size_t(c)] = n[c] ? m[c] / n[c] : 0.0;",
     "phasebench_sparse", [("sparse_test", "Edof.*BackProjection*")]),
    ("dc-backprojection-residual-sign", "methods/sparse/src/edof.cpp",
     "for (std::size_t q = 0; q < raw.data.size(); ++q) residual[j].data[q] -= again.data[q];",
     "for (std::size_t q = 0; q < raw.data.size(); ++q) residual[j].data[q] += again.data[q];",
     "phasebench_sparse", [("sparse_test", "Edof.*BackProjection*")]),
    ("dc-backprojection-vote-ignored", "methods/sparse/src/edof.cpp",
     "if (opt.sub < 0 && opt.dc_vote_px > 0) {", "if (false) {",
     "phasebench_sparse", [("sparse_test", "Edof.*BackProjection*")]),
    ("zero-context-atom-blur-flipped", "methods/sparse/src/multifocus.cpp",
     "const int sy = y - dy;", "const int sy = y + dy;",
     "phasebench_sparse", [("sparse_test", "MultiFocus.ZeroContext*")]),
    ("harness-psnr-in-linear-light", "benchmark/harness/src/scoring.cpp",
     "const Image ref = t.score_on_values ? t.aif : linear_to_srgb(t.aif), test = t.score_on_values ? rgb : linear_to_srgb(rgb);",
     "const Image ref = t.aif, test = rgb;",
     "phasebench_bench", [("bench_test", "Scoring.*")]),
    ("harness-mad-textured-uses-the-flat-mask", "benchmark/harness/src/scoring.cpp",
     'metrics::psi_errors(psi, t.psi, &tex).mad', 'metrics::psi_errors(psi, t.psi, &flat).mad',
     "phasebench_bench", [("bench_test", "Scoring.*")]),
    ("resume-trusts-a-torn-item", "simulate/src/dataset.cpp",
     "if (hash_item_files(dir) == want) return true;", "if (want.is_array()) return true;",
     "phasebench_simulate", [("optics_test", "Dataset.UniformBuild*")]),
    ("metrics-ignores-encodings", "apps/cmd_metrics.cpp",
     "test = to_space(std::move(test), te, space);", "test = to_space(std::move(test), space, space);",
     "phasebench", [("hostile_input_test", "*")]),
    ("refocus-accepts-invalid-depth", "apps/cmd_applications.cpp",
     "  if (bad.count)\n    throw UsageError(command + \" --depth \"", "  if (false)\n    throw UsageError(command + \" --depth \"",
     "phasebench", [("hostile_input_test", "*")]),
    ("reproduce-rows-from-primary-condition", "apps/cmd_reproduce_tables.cpp",
     "const json* e = entry(set, id);", "const json* e = entry(table2_sets.front(), id);",
     "phasebench", [("cli_test", "Cli.Reproduce*")]),
    ("hyper-laplacian-shrink-keeps-worse", "methods/baseline/src/hyper_laplacian.cpp",
     "return e_root < e_zero ? s * w : 0.0;", "return e_root > e_zero ? s * w : 0.0;",
     "phasebench_baseline", [("wiener_test", "HyperLaplacian.*")]),
    ("hyper-laplacian-adjoint-flipped", "methods/baseline/src/hyper_laplacian.cpp",
     "o[u] = a[(u + W - 1) % W] - a[u] + bu[u] - b[u];", "o[u] = a[u] - a[(u + W - 1) % W] + bu[u] - b[u];",
     "phasebench_baseline", [("wiener_test", "HyperLaplacian.*")]),
    ("psi-map-layers-read-image-unchanged", "methods/baseline/src/layered.cpp",
     "  if (std::all_of(layers.layer.begin(), layers.layer.end(), [l](int v) { return v == l; })) return rgb;", "  return rgb;",
     "phasebench_baseline", [("wiener_test", "PsiMapDeconvolution.*")]),
    ("blind-correlation-as-convolution", "methods/baseline/src/blind_deconvolution.cpp",
     "cv::mulSpectrums(b, a, out, 0, conj_a);", "cv::mulSpectrums(a, b, out, 0, conj_a);",
     "phasebench_baseline", [("wiener_test", "BlindDeconvolution.*")]),
    ("fft-canvas-kernel-flipped", "methods/baseline/src/fft_canvas.h",
     "c.kernel.at<double>((y - r + H) % H, (x - r + W) % W) = k.at(x, y);",
     "c.kernel.at<double>((r - y + H) % H, (r - x + W) % W) = k.at(x, y);",
     "phasebench_baseline", [("wiener_test", "Wiener.*"), ("wiener_test", "HyperLaplacian.*")]),
    ("wiener-white-signal-nsr", "methods/baseline/src/wiener.cpp",
     "nsr_scale * std::max(1e-12, sigma * sigma) * (freq2(x, y) + f0 * f0) / amplitude;",
     "nsr_scale * std::max(1e-12, sigma * sigma) * (0.25 + f0 * f0) / amplitude;",
     "phasebench_baseline", [("wiener_test", "Wiener.*")]),
    ("fcn-normalisation-box-one-short", "methods/fcn/src/network.cpp",
     "      hi[i] = std::min<std::int64_t>(n, std::int64_t(i) + r + 1);", "      hi[i] = std::min<std::int64_t>(n, std::int64_t(i) + r);",
     "phasebench_fcn", [("fcn_test", "FcnModel.Exposure*")]),
    ("fcn-interior-mask-keeps-edges", "methods/fcn/src/evaluate.cpp",
     "&& edges.data[i] <= 0.5f ? 1.0f : 0.0f;", "&& edges.data[i] <= 1.5f ? 1.0f : 0.0f;",
     "phasebench_fcn", [("fcn_test", "FcnTrain.FcnDiscreteAndContinuousLossesFall")]),
    ("fcn-torch-threads-not-pinned", "methods/fcn/src/network.cpp",
     "  if (torch::get_num_threads() != n) torch::set_num_threads(n);",
     "  (void)n;",
     "phasebench_fcn", [("fcn_test", "FcnModel.InferenceLeavesTheProcessAtPhasebenchsThreadCount")]),
    ("omp-argmax-tie-takes-the-later-atom", "methods/sparse/src/omp.cpp",
     "if (v > best || (v == best && v > 0 && i < at)) best = v, at = i;",
     "if (v > best || (v == best && v > 0 && i > at)) best = v, at = i;",
     "phasebench_sparse", [("sparse_test", "BatchOmp.*")]),
    ("omp-argmax-tail-ignored", "methods/sparse/src/omp.cpp",
     "for (; k < k_atoms; ++k) {  // the tail's indices follow every lane's",
     "for (; k < k_atoms - 1; ++k) {  // the tail's indices follow every lane's",
     "phasebench_sparse", [("sparse_test", "BatchOmp.*")]),
    ("omp-update-upper-half-reads-the-lower", "methods/sparse/src/omp.cpp",
     "b1 += gj * load4(columns[j] + k + 4);", "b1 += gj * load4(columns[j] + k);",
     "phasebench_sparse", [("sparse_test", "BatchOmp.*")]),
    ("omp-product-block-reads-the-first-block", "methods/sparse/src/omp.cpp",
     "corr.noalias() = dt_ * x.middleCols(c0, w);",
     "corr.noalias() = dt_ * x.leftCols(w);",
     "phasebench_sparse", [("sparse_test", "BatchOmp.*")]),
    ("omp-product-last-block-short", "methods/sparse/src/omp.cpp",
     "blocks = (x.cols() + block - 1) / block;",
     "blocks = x.cols() / block;",
     "phasebench_sparse", [("sparse_test", "BatchOmp.*")]),
    ("omp-block-norm-of-the-wrong-signal", "methods/sparse/src/omp.cpp",
     "x.col(c0 + j).squaredNorm()",
     "x.col(j).squaredNorm()",
     "phasebench_sparse", [("sparse_test", "BatchOmp.*")]),
    ("dictionary-patch-size-lost", "methods/sparse/src/dictionary.cpp",
     "  d.patch = opt.patch;", "  d.patch = 8;",
     "phasebench_sparse", [("sparse_test", "Edof.TwelvePixel*")]),
    ("patch-bands-drop-a-row", "methods/sparse/include/phasebench/methods/sparse/patches.h",
     "for (int y = std::max(0, r0 - y0); y < std::min(patch, r1 - y0); ++y) add(i, y);",
     "for (int y = std::max(0, r0 - y0); y < std::min(patch, r1 - y0 - 1); ++y) add(i, y);",
     "phasebench_sparse", [("sparse_test", "Patches.*"), ("sparse_test", "Edof.*BackProjection*")]),
    ("fcn-continuous-pretrained-layers-frozen", "methods/fcn/src/train.cpp",
     "std::make_unique<torch::optim::AdamOptions>(opt.learning_rate * opt.pretrained_factor));",
     "std::make_unique<torch::optim::AdamOptions>(0.0 * opt.pretrained_factor));",
     "phasebench_fcn", [("fcn_test", "FcnTrain.FcnDiscreteAndContinuousLossesFall")]),
    ("fcn-two-hot-collapses-to-the-lower-class", "methods/fcn/src/train.cpp",
     "  q.scatter_add_(1, k + 1, f);", "  q.scatter_add_(1, k, f);",
     "phasebench_fcn", [("fcn_test", "FcnTrain.TwoHot*")]),
    ("class-centre-mask-twice-as-wide", "metrics/src/classification.cpp",
     "<= fraction * c.step ? 1.0f : 0.0f;", "<= 2 * fraction * c.step ? 1.0f : 0.0f;",
     "phasebench_metrics", [("metrics_test", "Confusion.ClassCentre*")]),
    ("fcn-shift-and-stitch-not-moved-back", "methods/fcn/src/network.cpp",
     ".slice(1, sy, sy + H).slice(2, sx, sx + W);", ".slice(1, 0, H).slice(2, 0, W);",
     "phasebench_fcn", [("fcn_test", "FcnModel.ShiftAndStitch*")]),
    ("fcn-frame-stage-key-ignores-its-start", "methods/fcn/src/train.cpp",
     '{"start", data_digest(state)}', '{"start", std::string()}',
     "phasebench_fcn", [("fcn_test", "FcnTrain.WholeFrame*")]),
    ("fcn-resume-ignores-the-data", "methods/fcn/src/train.cpp",
     'if (state.contains("data") && state.at("data") != data) {', 'if (false && state.contains("data")) {',
     "phasebench_fcn", [("fcn_test", "FcnTrain.ClassifierResumes*")]),
    ("fcn-frame-stage-digest-empty", "methods/fcn/src/train.cpp",
     "    data = data_digest(all);", "    data.clear();",
     "phasebench_fcn", [("fcn_test", "FcnTrain.WholeFrame*")]),
    ("fcn-fold-drops-running-mean", "methods/fcn/src/network.cpp",
     "const torch::Tensor b = bn->bias - s * bn->running_mean;", "const torch::Tensor b = bn->bias;",
     "phasebench_fcn", [("fcn_test", "FcnModel.Folded*")]),
    ("fcn-flat-prior-multiplies", "methods/fcn/src/network.cpp",
     "log_prior.defined() ? s - log_prior : s", "log_prior.defined() ? s + log_prior : s",
     "phasebench_fcn", [("fcn_test", "FcnModel.FlatPrior*")]),
    ("fcn-class-prior-rounds-down", "methods/fcn/src/recipe.cpp",
     "std::nearbyint((b.at(\"psi\").get<double>() - lo) / step)", "std::floor((b.at(\"psi\").get<double>() - lo) / step)",
     "phasebench_fcn", [("fcn_test", "FcnRecipe.ClassPrior*")]),
    ("fcn-images-set-ignores-the-camera", "methods/fcn/src/recipe.cpp",
     'const std::string key = loc.spec.dump() + "|" + cam_text;', 'const std::string key = images_spec.string();',
     "phasebench_fcn", [("fcn_test", "FcnRecipe.ImagesSet*")]),
    ("fcn-class-loss-ignores-its-weight", "methods/fcn/src/train.cpp",
     "/ count + opt.class_loss_weight * ce;", "/ count + ce;",
     "phasebench_fcn", [("fcn_test", "FcnTrain.ContinuousClassLoss*")]),
    ("dictionary-sources-matched-by-name", "methods/sparse/src/dictionary.cpp",
     "(digest[k] == sha ? hit : same_name) = k;", "hit = k;",
     "phasebench_sparse", [("sparse_test", "Dictionary.TrainingFiles*")]),
    ("suite-method-datasets-ignored", "benchmark/harness/src/runner.cpp",
     "      if (!suite.runs_on(mi, ds)) continue;", "      if (false && !suite.runs_on(mi, ds)) continue;",
     "phasebench_bench", [("bench_test", "Harness.DiffractionCeiling*")]),
    ("bootstrap-interval-of-the-median", "benchmark/harness/src/leaderboard.cpp",
     '{"ci95", {ci.lo, ci.hi}}', '{"ci95", {median(f), ci.hi}}',
     "phasebench_bench", [("bench_test", "Scoring.*")]),
    # The render-check measure that exposed the old denoiser's smoothing: with a or b alone the
    # "systematic" error would be the whole error, noise included.
    ("render-systematic-error-from-one-seed", "render/src/postprocess.cpp",
     "          acc->cross += bias * bias_b;", "          acc->cross += bias * bias;",
     "phasebench_render", [("render_postprocess_test", "RenderPost.CompareRenders*")]),
    ("light-path-rest-dropped", "render/src/postprocess.cpp",
     "+ gc * rg[3 * x + c] + rest;", "+ gc * rg[3 * x + c];",
     "phasebench_render", [("render_postprocess_test", "RenderPost.LightPath*")]),
    # The presets point-sample (filter 0.01 px): a scene script that kept Blender's 1.5 px filter
    # would blend surfaces at every edge again.
    ("render-filter-width-ignored", "scenes/phasebench_scene.py",
     'FILTER = float(SPEC.get("filter_width_px", 1.5))', "FILTER = 1.5",
     "phasebench_render", [("render_test", "Render.PointSampled*")]),
    ("render-depth-from-colour-wrong-pass", "scenes/phasebench_scene.py",
     '([("depth_render", "Depth")] if DEPTH_PASS == "colour" else [])', '([("depth_render", "Alpha")] if DEPTH_PASS == "colour" else [])',
     "phasebench_render", [("render_test", "Render.DepthFromThePointSampled*")]),
    ("grouped-occlusion-no-background", "simulate/src/imaging.cpp",
     "multiply_add(e, cum, href->data(), ns);", "(void)href;",
     "phasebench_simulate", [("optics_test", "ImagingReference.Grouped*")]),
    ("grouped-occlusion-group-of-bin", "simulate/src/imaging.cpp",
     "while (k1 < present.size() && present[k1].first / G == g) ++k1;", "while (k1 < present.size() && present[k1].first / G == g && k1 < k0 + 1) ++k1;",
     "phasebench_simulate", [("optics_test", "ImagingReference.Grouped*")]),
    ("ssim-volume-no-channel-axis", "metrics/src/image_metrics.cpp",
     "wc[std::size_t(c) * C + std::size_t(std::clamp(c + k - R, 0, C - 1))] += g[std::size_t(k)];",
     "wc[std::size_t(c) * C + std::size_t(c)] += g[std::size_t(k)];",
     "phasebench_metrics", [("metrics_test", "SsimVolume.*")]),
    ("ssim-volume-wrapped-border", "metrics/src/image_metrics.cpp",
     "const int xx = std::clamp(x + k - R, 0, W - 1);", "const int xx = ((x + k - R) % W + W) % W;",
     "phasebench_metrics", [("metrics_test", "SsimVolume.*")]),
    ("values-scored-in-srgb", "benchmark/harness/src/scoring.cpp",
     "const Image ref = t.score_on_values ? t.aif : linear_to_srgb(t.aif)", "const Image ref = linear_to_srgb(t.aif)",
     "phasebench_bench", [("bench_test", "Scoring.*")]),
    ("values-decoded-anyway", "core/src/image_io.cpp",
     "if (decode_srgb) img = srgb_to_linear(img);", "img = srgb_to_linear(img);",
     "phasebench_core", [("optics_test", "Dataset.PhotoEncoding*")]),
    ("values-exr-read-as-light", "simulate/src/dataset.cpp",
     "Image v = linear_to_srgb(read_linear_rgb(file));", "Image v = read_linear_rgb(file);",
     "phasebench_simulate", [("optics_test", "Dataset.PhotoEncoding*")]),
    ("corrected-spec-replaces-a-built-set", "simulate/src/dataset.cpp",
     "    if (holds_items())\n", "    if (false)\n",
     "phasebench_simulate", [("optics_test", "Dataset.ACorrectedSpec*")]),
    ("pictures-of-values-encoded", "benchmark/harness/src/scoring.cpp",
     "if (!on_values) return linear_to_srgb(rgb);", "return linear_to_srgb(rgb);",
     "phasebench_bench", [("bench_test", "Scoring.Pictures*")]),
    ("dictionary-values-decoded", "methods/sparse/src/dictionary.cpp",
     "Image im = photo_values ? read_rgb_values(f) : read_linear_rgb(f);", "Image im = read_linear_rgb(f);",
     "phasebench_sparse", [("sparse_test", "Dictionary.PhotoValues*")]),
    ("patch-window-ignored", "methods/sparse/src/patches.cpp",
     "const float w = window.empty() ? 1.0f : window[std::size_t(y) * patch + x];", "const float w = 1.0f;",
     "phasebench_sparse", [("sparse_test", "Patches.Windowed*")]),
    ("lista-deepen-repeats-first-layer", "methods/lista/src/train.cpp",
     "    n.s.push_back(net.s.back());", "    n.s.push_back(net.s.front());",
     "phasebench_lista_train", [("lista_test", "ListaTraining.WarmStart*")]),
    ("lista-init-from-ignored", "methods/lista/src/train.cpp",
     "Network initial_network(const ListaTrainSpec& spec) {\n  if (!spec.init_from.empty()) {",
     "Network initial_network(const ListaTrainSpec& spec) {\n  if (false) {",
     "phasebench_lista_train", [("lista_test", "ListaTraining.WarmStart*")]),
    ("lista-transpose-keeps-target", "methods/lista/src/train.cpp",
     "o.target.row(c * p2 + x * p + y) = t.target.row(c * p2 + y * p + x);", "o.target.row(c * p2 + y * p + x) = t.target.row(c * p2 + y * p + x);",
     "phasebench_lista_train", [("lista_test", "ListaTraining.Transposed*")]),
    ("lista-transpose-any-pupil", "methods/lista/src/train.cpp",
     "if (!simulate::Optics(s.camera).radially_symmetric())", "if (false)",
     "phasebench_lista_train", [("lista_test", "ListaTraining.Transposed*")]),
]


def run(cmd, **kw):
    return subprocess.run(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **kw)


def build(target):
    r = run(["cmake", "--build", "--preset", "release", "--target", target])
    return r.returncode == 0, r.stdout[-2000:]


def main(names):
    todo = [m for m in MUTANTS if not names or m[0] in names]
    if names and len(todo) != len(names):
        sys.exit("mutation-check: unknown mutant(s): " + ", ".join(set(names) - {m[0] for m in MUTANTS}))
    survived, results = [], []
    touched = set()
    try:
        for name, rel, orig, mutant, target, tests in todo:
            path = os.path.join(ROOT, rel)
            src = open(path).read()
            if src.count(orig) != 1:
                sys.exit(f"mutation-check: {name}: the original snippet occurs {src.count(orig)} times in {rel}; update the mutant")
            t0 = time.time()
            touched.add((path, src, target))
            open(path, "w").write(src.replace(orig, mutant))
            ok, log = build(target)
            if not ok:
                open(path, "w").write(src)
                sys.exit(f"mutation-check: {name}: the mutant does not compile; fix the mutant\n{log}")
            killed_by = []
            # The mutated file stays until its tests ran: a script (scenes/*.py) is read at run time.
            for binary, flt in tests:
                r = run([os.path.join(T, binary), "--gtest_filter=" + flt, "--gtest_brief=1"], timeout=600)
                if r.returncode != 0:
                    killed_by.append(f"{binary} {flt}")
            open(path, "w").write(src)
            status = "killed" if killed_by else "SURVIVED"
            if not killed_by:
                survived.append(name)
            results.append((name, status, ", ".join(killed_by), time.time() - t0))
            print(f"{name:45s} {status:9s} {time.time() - t0:6.1f} s  {', '.join(killed_by)}", flush=True)
    finally:
        for path, src, target in touched:
            open(path, "w").write(src)
        for target in sorted({t for _, _, t in touched}):
            build(target)
    print(f"mutation-check: {len(results) - len(survived)} of {len(results)} mutants killed")
    if survived:
        sys.exit("mutation-check: survived (no test caught them): " + ", ".join(survived))


if __name__ == "__main__":
    main(sys.argv[1:])
