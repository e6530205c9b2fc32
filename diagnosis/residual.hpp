#pragma once
// What the residual (measured - model) looks like, beyond any library of effects: how it varies with
// pull speed, plate rise (displacement), time (phases of the pull) and force, and what frequencies it
// holds, so a user can tell what kind of effect to write.
//
// Rationale.
// - Pull force F_L only: the channel every effect acts on and every bench records.
// - Displacement is the plate rise since the pull started, speed x (t - t_pull) with t_pull from the
//   phases (bench files rarely record the rise).
// - Force dependence is a least-squares slope of the residual on the base force: a residual that is
//   k F_base is a stiffness or strength off by k, one that does not follow the force is an added term.
// - Spectrum: the residual of each curve, resampled on a uniform grid, mean removed, Hann-windowed,
//   zero-padded to a power of two (radix-2 FFT); power spectra are averaged over curves on the
//   frequency grid of the shortest-Nyquist curve. A peak is a local maximum above 10 x the median power
//   and above two frequency bins.
#include <string>
#include <vector>

namespace plantdem::diagnosis {

struct AlignedCurve;

struct SpeedRow {
  double speed = 0.0;          ///< m/s
  std::size_t curves = 0;
  double bias = 0.0;           ///< N, mean residual (measured - model)
  double rms = 0.0;            ///< N
  double relative_rms = 0.0;   ///< rms / max |measured|
  double noise = 0.0;          ///< N, measured noise sigma
};

struct BinRow {
  std::string label;           ///< phase name or displacement range
  double lo = 0.0, hi = 0.0;   ///< s or m
  std::size_t samples = 0;
  double bias = 0.0, rms = 0.0;  ///< N
};

struct SpectrumPeak {
  double frequency = 0.0;      ///< Hz
  double power_fraction = 0.0; ///< of the residual's power within +-2 bins of the peak
};

struct ResidualDescription {
  double rms = 0.0;            ///< N, all curves
  double noise = 0.0;          ///< N, pooled measured noise sigma
  std::vector<SpeedRow> by_speed;
  double speed_slope = 0.0;    ///< N per m/s: least-squares slope of the bias on the speed
  double speed_correlation = 0.0;  ///< of the rms with the speed (0 with fewer than 3 speeds)
  std::vector<BinRow> by_phase;
  std::vector<BinRow> by_displacement;  ///< plate rise in 5 bins over the pull
  double force_slope = 0.0;    ///< residual per N of base force (-)
  double force_correlation = 0.0;
  std::vector<double> spectrum_frequency, spectrum_power;  ///< Hz, N^2/Hz (averaged)
  std::vector<SpectrumPeak> peaks;  ///< strongest first, at most 3
  double low_fraction = 0.0;   ///< of the power below 5 Hz (the pull's own time scale)
  double mid_fraction = 0.0;   ///< 5-50 Hz
  double high_fraction = 0.0;  ///< above 50 Hz (sensor noise, resonances)
  std::vector<std::string> text;  ///< sentences, most telling first
};

/// Describes the F_L residual of the aligned curves.
ResidualDescription describe_residual(const std::vector<AlignedCurve>& curves);

/// Power spectrum of a uniformly sampled series (interval dt): one-sided, Hann window, mean removed.
/// Returns {frequencies (Hz), power density (unit^2/Hz)}.
std::pair<std::vector<double>, std::vector<double>> power_spectrum(const std::vector<double>& y, double dt);

}  // namespace plantdem::diagnosis
