// Hot-path kernels for deterministic instruction counting (valgrind --tool=callgrind), the CI
// regression mode for noisy shared machines. Built from the kernels' sources alone (no image I/O,
// no plugin; OpenImageIO, which the project once used, ran rdtscp in a static initialiser that
// valgrind 3.19 cannot execute). Inputs are generated from fixed seeds, so a run's instruction count
// depends only on the code. Usage: instr_kernels WORKLOAD [--slow]
//   omp   Batch-OMP, 64x192 dictionary, 4000 signals, sparsity 8
//   psf   thesis-kowa PSFs of the three channels at 12 Psi values
//   ssim  SSIM of two 256x256 RGB images
//   lista LISTA forward pass, T = 4, code size 128, 4000 patches (random weights: every product is dense)
//   imaging the coded image, tiled algorithm, linear and occlusion models, 192x96 with a per-pixel
//           scattered map of 8 bins (kernels capped at 33 px)
//   grouped the same map through the grouped occlusion model (groups of 30 bins, 64-px tiles)
//   lowrank the linear model through the low-rank PSF basis (coarse Psi grid), frame and tiles
//   --slow runs the workload twice (a deliberately slowed method, for the regress tests)
#include <cstring>
#include <iostream>
#include <random>
#include <vector>

#include "phasebench/core/parallel.h"
#include "phasebench/methods/lista/network.h"
#include "phasebench/methods/sparse/omp.h"
#include "phasebench/metrics/image_metrics.h"
#include "phasebench/simulate/imaging.h"
#include "phasebench/simulate/optics.h"
#include "phasebench/simulate/psi_map.h"

using namespace phasebench;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: instr_kernels omp|psf|ssim|lista|imaging|grouped|lowrank [--slow]\n";
    return 2;
  }
  set_thread_count(1);
  const std::string w = argv[1];
  const int reps = (argc > 2 && std::strcmp(argv[2], "--slow") == 0) ? 2 : 1;
  std::mt19937_64 g(7);
  std::normal_distribution<double> nd;
  double check = 0;
  for (int r = 0; r < reps; ++r) {
    if (w == "omp") {
      Eigen::MatrixXd d(64, 192), x(64, 4000);
      for (Eigen::Index i = 0; i < d.size(); ++i) d.data()[i] = nd(g);
      for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = nd(g);
      sparse::normalise_columns(d);
      sparse::OmpOptions o;
      o.max_atoms = 8;
      const auto z = sparse::BatchOmp(d).encode(x, o);
      check += z.mean_count();
    } else if (w == "psf") {
      const simulate::Optics optics(simulate::load_camera("thesis-kowa"));
      for (int k = 0; k < 12; ++k)
        for (int c = 0; c < 3; ++c) check += optics.channel_psf(c, -4 + 1.25 * k).captured_energy;
    } else if (w == "ssim") {
      Image a(256, 256, 3), b(256, 256, 3);
      std::uniform_real_distribution<float> u(0, 1);
      for (auto& v : a.data) v = u(g);
      for (std::size_t i = 0; i < b.data.size(); ++i) b.data[i] = 0.8f * a.data[i] + 0.2f * u(g);
      check += metrics::ssim(a, b);
    } else if (w == "lista") {
      auto random = [&](Eigen::Index r, Eigen::Index c, double scale) {
        Eigen::MatrixXf m(r, c);
        for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = float(scale * nd(g));
        return m;
      };
      lista::Network net;
      net.w = random(128, 64, 0.1);
      for (int l = 0; l < 3; ++l) net.s.push_back(random(128, 128, 0.05));
      for (int l = 0; l < 4; ++l) net.theta.push_back(Eigen::VectorXf::Constant(128, 0.01f));
      net.decoder = random(192, 128, 0.1);
      check += double(lista::lista_forward(net, random(64, 4000, 0.1)).sum());
    } else if (w == "imaging" || w == "grouped") {
      // One 192x96 frame with a per-pixel scattered map of bins 0, 20, ..., 140. imaging: the linear
      // and the exact occlusion model; grouped: the grouped occlusion model (occlusion_group_bins) in
      // groups of 30 bins, so most groups hold two bins. 64-px tiles.
      simulate::CameraConfig cam = simulate::load_camera("thesis-kowa");
      cam.psf.max_kernel_px = 33;
      const simulate::Optics optics(cam);
      simulate::PsfCache psfs(optics);
      Image rgb(192, 96, 3), psi(192, 96, 1);
      std::uniform_real_distribution<float> u(0, 1);
      std::uniform_int_distribution<int> pick(0, 7);
      for (auto& v : rgb.data) v = u(g);
      for (auto& v : psi.data) v = float(-4 + 2 * pick(g));
      const simulate::PsiMap m = simulate::psi_map_from_psi(cam, psi);
      std::vector<simulate::ImagingOptions> runs(w == "imaging" ? 2 : 1);
      if (w == "imaging") runs[0].model = simulate::BlurModel::Linear;
      else runs[0].occlusion_group_bins = 30;
      for (simulate::ImagingOptions& o : runs) {
        o.algorithm = simulate::ImagingAlgorithm::Tiles;
        o.tile_px = 64;
        check += double(simulate::form_coded_image(rgb, m, psfs, o).data[100]);
      }
    } else if (w == "lowrank") {
      // The low-rank path: basis of a coarse Psi grid (29 bins, so building it does not swamp the
      // count), then the image with quantised and with continuous Psi over the whole frame, and
      // quantised in 64-px overlap-save tiles (the layout large frames get).
      simulate::CameraConfig cam = simulate::load_camera("thesis-kowa");
      cam.psf.max_kernel_px = 33;
      cam.psi_step = 0.5;
      const simulate::Optics optics(cam);
      simulate::PsfCache psfs(optics);
      Image rgb(192, 96, 3), psi(192, 96, 1);
      std::uniform_real_distribution<float> u(0, 1);
      for (auto& v : rgb.data) v = u(g);
      for (auto& v : psi.data) v = -4 + 14 * u(g);
      const simulate::PsiMap m = simulate::psi_map_from_psi(cam, psi);
      for (int run = 0; run < 3; ++run) {
        simulate::ImagingOptions o;
        o.model = simulate::BlurModel::Linear;
        o.lowrank_tolerance = 1e-4;
        o.continuous_psi = run == 1;
        o.tile_px = run == 2 ? 64 : 1 << 20;
        check += double(simulate::form_coded_image(rgb, m, psfs, o).data[100]);
      }
    } else {
      std::cerr << "instr_kernels: unknown workload " << w << "\n";
      return 2;
    }
  }
  std::cout << w << " " << check << "\n";
  return 0;
}
