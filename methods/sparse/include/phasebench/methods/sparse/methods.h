#pragma once
// The sparse family's methods for the registry: omp (blind EDOF over the multi-focus dictionary),
// omp-psi (told the true Psi), sparse-depth (depth by dictionary scoring).
#include "phasebench/methods/registry.h"

namespace phasebench::sparse {
void register_sparse_methods(methods::Registry& r);
// The Psi candidates of sparse depth when none are given: every integer Psi of the thesis range.
std::vector<double> default_depth_psis();
}  // namespace phasebench::sparse
