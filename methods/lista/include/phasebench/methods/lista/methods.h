#pragma once
// LISTA for the registry: lista (a trained model by name or folder; float or the FPGA's fixed
// point) and the presets lista-t4 / lista-t8 (the shipped blind models).
#include "phasebench/methods/registry.h"

namespace phasebench::lista {
void register_lista_methods(methods::Registry& r);
}
