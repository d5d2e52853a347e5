#pragma once
// The FCN for the registry: fcn (continuous Psi, the regression head) and the preset fcn-discrete
// (15 classes). It links LibTorch, so it is registered from the plugin libphasebench_torch.so,
// which the registry loads the first time an fcn method is made.
#include "phasebench/methods/registry.h"

namespace phasebench::fcn {
void register_fcn_methods(methods::Registry& r);
}
