#pragma once
// The baselines every leaderboard needs beside the real methods: the demosaiced raw (the "raw
// input" of Table 2), Wiener deconvolution told the true Psi (a classical bound), and a constant
// Psi guess (the floor of depth estimation).
#include "phasebench/methods/registry.h"

namespace phasebench::baseline {
void register_baseline_methods(methods::Registry& r);
}
