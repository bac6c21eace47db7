// models/thesis_reference.hpp — the published results of the thesis, chapter 8, tables 4–6
// (Malmberg, "Flexible Beams in Dymola", Lund 2010): Dymola (Dassl, tolerance 1e-5) and Abaqus
// (fixed step 1e-4 s). Translations in m, rotations in rad, local to frame_a.
#pragma once

#include <array>

namespace flexframe::thesis {

using Row = std::array<double, 3>;

struct Pair {
  Row dymola, abaqus;
};

// Table 4: ForceXZTorqueXZ, first amplitude (t = 0.012 s) and steady state.
inline const Pair kTable4FirstTranslation{{5.71426e-6, 21.8086e-3, 15.0232e-3},
                                          {5.71427e-6, 22.0038e-3, 15.1020e-3}};
inline const Pair kTable4FirstRotation{{43.7476e-3, -21.8086e-3, 38.5705e-3},
                                       {43.8206e-3, -22.0038e-3, 38.9579e-3}};
inline const Pair kTable4SteadyTranslation{{5.71429e-6, 13.7143e-3, 9.14286e-3},
                                           {5.71429e-6, 13.7143e-3, 9.14218e-3}};
inline const Pair kTable4SteadyRotation{{43.7477e-3, -13.7143e-3, 27.4286e-3},
                                        {43.8208e-3, -13.7143e-3, 27.4286e-3}};

// Table 5: ForceYGTorqueY, components y and z only (x is not loaded); first entry unused.
inline const Pair kTable5FirstTranslation{{0.0, 14.6436e-3, -21.8084e-3},
                                          {0.0, 14.7126e-3, -22.0038e-3}};
inline const Pair kTable5FirstRotation{{0.0, 38.5702e-3, 21.2959e-3},
                                       {0.0, 38.9579e-3, 21.4784e-3}};
inline const Pair kTable5SteadyTranslation{{0.0, 8.91583e-3, -13.7143e-3},
                                           {0.0, 8.91215e-3, -13.7143e-3}};
inline const Pair kTable5SteadyRotation{{0.0, 27.4286e-3, 13.4116e-3},
                                        {0.0, 27.4286e-3, 13.4055e-3}};

// Table 6: TranslationX, Y, Z — mean of the eight last maximum amplitudes of the local
// displacement along the direction of motion.
inline const Pair kTable6{{7.57182e-6, 9.69540e-3, 9.69540e-3},
                          {7.59959e-6, 9.80714e-3, 9.80714e-3}};

/// Time of the first amplitude in tables 4 and 5 [s].
inline constexpr double kFirstAmplitudeTime = 0.012;

}  // namespace flexframe::thesis
