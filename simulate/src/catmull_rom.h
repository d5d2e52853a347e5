#pragma once
// Catmull-Rom weights of the samples i-1, i, i+1, i+2 for a point u in [0, 1] between i and i+1,
// shared by PsfBasis::coefficients_at and the low-rank imaging path (so both interpolate alike).
namespace phasebench::simulate {
template <class T>
inline void catmull_rom_weights(T u, T w[4]) {
  w[0] = u * ((2 - u) * u - 1) / 2;
  w[1] = (u * u * (3 * u - 5) + 2) / 2;
  w[2] = u * ((4 - 3 * u) * u + 1) / 2;
  w[3] = u * u * (u - 1) / 2;
}
}  // namespace phasebench::simulate
