// Measured against simulated pull curves.
//
// Units: every column names its unit (the measured-data format, analysis/csv_table.hpp); values are
// converted to SI at the door, so F_L_kN is read as newtons. A quantity written in different units in
// different files is refused rather than converted: among bench exports that is far more often a relabelled
// column than a real kN file, and the user is the one who knows.
//
// Alignment: one time shift per measured curve, estimated on F_L (the pull force has the sharpest
// feature, the breakout) and applied to every channel, since the bench's clock is one clock. Then a zero
// offset per channel: the median of measured - simulated over the first `offset_window_s` of the overlap,
// where both record the unloaded sensor (load cells read non-zero before the pull; the simulation starts
// at zero). All reported times are in the simulated run's clock, so windows of repeats with different
// bench start times can be averaged.
//
// Where it fails: every (condition, channel, phase) is scored by its RMSE over the channel's scale
// (max |measured|), so a clamp-force and a pull-force error can be ranked together; the error is then
// described by the phase's natural measure: the peak for breakout, the mean elsewhere, in the channel's
// unit where the measured mean is too small (under 10 % of the scale) for a percentage to mean anything.
// A phase whose RMSE is within `noise_factor` noise sigmas of the bench noise is not called a failure.
#include "analysis/compare.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <set>

#include "analysis/csv_table.hpp"
#include "solver/error.hpp"
#include "support/format.hpp"

namespace plantdem::analysis {

using support::format_number;

namespace fs = std::filesystem;

namespace {

struct UnitRow {
  const char* suffix;
  Dimension dimension;
  double to_si;
};

// Longest suffixes first: "m_s" must win over "s", "mm_s" over "m_s", "ms" over "s".
const UnitRow kUnits[] = {
    {"mm_s", Dimension::velocity, 1e-3}, {"m_s", Dimension::velocity, 1.0},
    {"kPa", Dimension::pressure, 1e3},   {"MPa", Dimension::pressure, 1e6},
    {"Pa", Dimension::pressure, 1.0},    {"kN", Dimension::force, 1e3},
    {"mN", Dimension::force, 1e-3},      {"N", Dimension::force, 1.0},
    {"ms", Dimension::time, 1e-3},       {"s", Dimension::time, 1.0},
    {"mm", Dimension::length, 1e-3},     {"cm", Dimension::length, 1e-2},
    {"m", Dimension::length, 1.0},       {"Hz", Dimension::frequency, 1.0},
    {"1", Dimension::dimensionless, 1.0},
};

// Names that carry no unit because the quantity has none (paper eq 27's slip ratio).
const std::set<std::string> kDimensionless = {"eta"};

std::string unit_list() {
  std::string s;
  for (const auto& u : kUnits) s += (s.empty() ? "" : ", ") + std::string(u.suffix);
  return s;
}

std::optional<NamedUnit> try_parse(const std::string& name) {
  if (kDimensionless.count(name)) return NamedUnit{name, "", Dimension::dimensionless, 1.0};
  for (const auto& u : kUnits) {
    const std::string suf = std::string("_") + u.suffix;
    if (name.size() > suf.size() && name.compare(name.size() - suf.size(), suf.size(), suf) == 0)
      return NamedUnit{name.substr(0, name.size() - suf.size()), u.suffix, u.dimension, u.to_si};
  }
  return std::nullopt;
}

std::optional<double> parse_number(const std::string& s) {
  double v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::string at_line(const std::string& file, int line) { return file + ":" + std::to_string(line); }

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

bool close(double a, double b) { return std::abs(a - b) <= 1e-3 * std::max(std::abs(a), std::abs(b)) + 1e-12; }

}  // namespace

const char* dimension_name(Dimension d) {
  switch (d) {
    case Dimension::time: return "time";
    case Dimension::force: return "force";
    case Dimension::length: return "length";
    case Dimension::velocity: return "velocity";
    case Dimension::pressure: return "pressure";
    case Dimension::frequency: return "frequency";
    case Dimension::dimensionless: return "dimensionless";
  }
  return "?";
}

NamedUnit parse_unit_name(const std::string& name, const std::string& where) {
  if (auto u = try_parse(name)) return *u;
  const auto us = name.rfind('_');
  const std::string problem =
      us == std::string::npos
          ? "column '" + name + "' has no unit suffix"
          : "column '" + name + "': unknown unit '" + name.substr(us + 1) + "'";
  throw InputError(where, problem,
                   "end the name with its unit after an underscore, one of " + unit_list() +
                       " (e.g. F_L_N, time_s), or convert the column");
}

// ---------------------------------------------------------------------------------------------------

namespace {

/// The columns in SI, one channel per quantity (time apart); the pull force from two load cells where
/// only those are given.
void read_channels(const CsvTable& tab, const std::string& hw, Recording& r) {
  std::map<std::string, std::string> column_of;  // quantity -> column name, to name duplicates
  bool have_time = false;
  for (std::size_t j = 0; j < tab.columns.size(); ++j) {
    const std::string& col = tab.columns[j];
    const NamedUnit u = parse_unit_name(col, hw);
    if (column_of.count(u.quantity))
      throw InputError(hw, u.quantity + " appears twice (" + column_of[u.quantity] + " and " + col + ")",
                       "keep one column per quantity, in one unit");
    column_of[u.quantity] = col;
    if (u.quantity == "time" && u.dimension != Dimension::time)
      throw InputError(hw, "column '" + col + "' is time but its unit '" + u.unit + "' is a " +
                               dimension_name(u.dimension),
                       "write time in s or ms (time_s)");
    if (u.quantity.rfind("F_", 0) == 0 && u.dimension != Dimension::force)
      throw InputError(hw, "column '" + col + "' is a force but its unit '" + u.unit + "' is a " +
                               dimension_name(u.dimension),
                       "write forces in N, kN or mN (e.g. " + u.quantity + "_N)");
    std::vector<double> v;
    v.reserve(tab.rows.size());
    for (const auto& row : tab.rows) v.push_back(row[j] * u.to_si);
    r.units[u.quantity] = u.unit;
    if (u.quantity == "time") {
      r.t = std::move(v);
      have_time = true;
    } else {
      r.channels[u.quantity] = std::move(v);
    }
  }
  std::string have;
  for (const auto& c : tab.columns) have += (have.empty() ? "" : ", ") + c;
  if (!have_time)
    throw InputError(hw, "missing column time_s (columns: " + have + ")",
                     "add a time column in seconds (time_s) as the first column");
  if (!r.has("F_L")) {
    // Two load cells under the platform carry the pull force between them.
    if (r.has("F_L1") && r.has("F_L2")) {
      if (r.units["F_L1"] != r.units["F_L2"])
        throw InputError(hw, "F_L1 is in " + r.units["F_L1"] + " but F_L2 in " + r.units["F_L2"],
                         "write both load cells in one unit");
      std::vector<double> sum(r.t.size());
      for (std::size_t i = 0; i < sum.size(); ++i) sum[i] = r.channels["F_L1"][i] + r.channels["F_L2"][i];
      r.channels["F_L"] = std::move(sum);
      r.units["F_L"] = r.units["F_L1"];
    } else {
      throw InputError(hw, "missing column F_L_N, the pull force (columns: " + have + ")",
                       "add the pull force as F_L_N (or both load cells as F_L1_N and F_L2_N)");
    }
  }
}

/// The samples' times must increase strictly.
void check_time_increases(const CsvTable& tab, const Recording& r) {
  for (std::size_t i = 1; i < r.t.size(); ++i)
    if (!(r.t[i] > r.t[i - 1]))
      throw InputError(at_line(r.source, tab.row_lines[i]),
                       "time " + format_number("%g", r.t[i]) + " s does not increase (line " +
                           std::to_string(tab.row_lines[i - 1]) + " has " + format_number("%g", r.t[i - 1]) +
                           " s)",
                       "sort the rows by time and remove repeated samples");
}

/// The header's conditions. Keys carry units like columns do; only the keys that decide the pairing are
/// read.
void read_condition(const CsvTable& tab, const std::string& role, Recording& r) {
  std::optional<double> speed, force;
  for (const auto& [key, value] : tab.conditions) {
    const auto u = try_parse(key);
    if (!u) continue;
    const bool is_speed = u->quantity == "pull_speed" && u->dimension == Dimension::velocity;
    const bool is_force = u->quantity == "clamp_force" && u->dimension == Dimension::force;
    if (!is_speed && !is_force) continue;
    const int line = tab.condition_lines.at(key);
    const auto v = parse_number(value);
    if (!v || *v <= 0)
      throw InputError(at_line(r.source, line), "condition " + key + " = '" + value + "' is not a positive number",
                       "write it as a number in the unit of its name (e.g. # pull_speed_m_s = 0.3)");
    if (is_speed) {
      if (speed) throw InputError(at_line(r.source, line), "pull speed given twice", "keep one pull_speed line");
      speed = *v * u->to_si;
      r.condition_line = line;
    } else {
      force = *v * u->to_si;
    }
  }
  if (!speed)
    throw InputError(at_line(r.source, tab.header_line), "no pull speed condition in the header",
                     "add a line '# pull_speed_m_s = 0.3' (the speed of this " + role + " pull) before the column names");
  r.condition.pull_speed = *speed;
  const auto mode = tab.conditions.find("clamp_mode");
  if (mode != tab.conditions.end()) {
    const int line = tab.condition_lines.at("clamp_mode");
    if (mode->second == "fixed_force") r.condition.clamp_mode = ClampMode::fixed_force;
    else if (mode->second == "until_no_slip") r.condition.clamp_mode = ClampMode::until_no_slip;
    else
      throw InputError(at_line(r.source, line), "clamp_mode '" + mode->second + "' is not a clamp mode",
                       "write fixed_force (a set clamp force, with clamp_force_N) or until_no_slip");
    if (r.condition.clamp_mode == ClampMode::fixed_force && !force)
      throw InputError(at_line(r.source, line), "clamp_mode is fixed_force but no clamp force is given",
                       "add a line '# clamp_force_N = 300'");
  } else {
    // Without a mode, a clamp force means a set force (paper 3.3); none means the paper 3.2 protocol.
    r.condition.clamp_mode = force ? ClampMode::fixed_force : ClampMode::until_no_slip;
  }
  if (r.condition.clamp_mode == ClampMode::fixed_force) r.condition.clamp_force = *force;
}

}  // namespace

Recording load_recording(const fs::path& csv, const std::string& role) {
  std::error_code ec;
  if (!fs::is_regular_file(csv, ec))
    throw InputError(csv.string(), role + " file not found", "check the path");
  const CsvTable tab = read_csv_table(csv);
  Recording r;
  r.source = tab.source;
  r.header_line = tab.header_line;
  r.header = tab.conditions;
  read_channels(tab, at_line(tab.source, tab.header_line), r);
  check_time_increases(tab, r);
  read_condition(tab, role, r);
  return r;
}

void check_consistent_units(const std::vector<const Recording*>& recordings) {
  struct First {
    std::string unit, source;
  };
  std::map<std::string, First> first;
  for (const Recording* r : recordings)
    for (const auto& [q, unit] : r->units) {
      const auto it = first.find(q);
      if (it == first.end()) {
        first[q] = {unit, r->source};
        continue;
      }
      if (it->second.unit != unit)
        throw InputError(at_line(r->source, r->header_line),
                         "mixed units: " + q + " is in " + (unit.empty() ? "no unit" : unit) + " here but in " +
                             it->second.unit + " in " + it->second.source,
                         "write " + q + " in one unit in every file (convert this column to " + q + "_" +
                             it->second.unit + ")");
    }
}

std::vector<PullCondition> conditions_of(const std::vector<Recording>& recordings) {
  std::vector<PullCondition> out;
  for (const auto& r : recordings)
    if (std::find(out.begin(), out.end(), r.condition) == out.end()) out.push_back(r.condition);
  std::sort(out.begin(), out.end());
  return out;
}

// ---------------------------------------------------------------------------------------------------

const ChannelComparison* CurveComparison::channel(const std::string& q) const {
  for (const auto& c : channels)
    if (c.quantity == q) return &c;
  return nullptr;
}

const ChannelSummary* ConditionSummary::channel(const std::string& q) const {
  for (const auto& c : channels)
    if (c.quantity == q) return &c;
  return nullptr;
}

namespace {

Series in_sim_clock(const Series& s, double shift) {
  Series out = s;
  for (auto& t : out.t) t -= shift;
  return out;
}

std::vector<PhaseError> phase_errors(const ChannelComparison& ch, const PhaseSegmentation& seg, double smoothing_s) {
  const std::vector<double> ms = smooth(ch.measured, smoothing_s);
  const std::vector<double> ss = smooth(ch.simulated, smoothing_s);
  std::vector<PhaseError> out;
  for (const auto& w : seg.windows) {
    if (!w.found) continue;
    PhaseError e;
    e.phase = w.phase;
    e.t_begin = w.t_begin;
    e.t_end = w.t_end;
    double se = 0, sb = 0, sm = 0;
    e.peak_measured = -HUGE_VAL, e.peak_simulated = -HUGE_VAL;
    for (std::size_t i = 0; i < ch.measured.t.size(); ++i) {
      const auto p = phase_at(seg, ch.measured.t[i]);
      if (!p || *p != w.phase) continue;
      const double d = ch.simulated.y[i] - ch.measured.y[i];
      se += d * d, sb += d, sm += std::abs(ch.measured.y[i]);
      e.peak_measured = std::max(e.peak_measured, ms[i]);
      e.peak_simulated = std::max(e.peak_simulated, ss[i]);
      ++e.samples;
    }
    if (e.samples == 0) continue;  // the phase lies outside the simulated run's time span
    const double n = static_cast<double>(e.samples);
    e.rmse = std::sqrt(se / n), e.bias = sb / n, e.mean_measured = sm / n;
    e.relative_bias = e.mean_measured > 0 ? e.bias / e.mean_measured : 0.0;
    e.peak_error = e.peak_measured != 0 ? (e.peak_simulated - e.peak_measured) / std::abs(e.peak_measured) : 0.0;
    out.push_back(e);
  }
  return out;
}

}  // namespace

CurveComparison compare_curve(const Recording& m, const Recording& s, const CompareOptions& opt) {
  CurveComparison c;
  c.measured_source = m.source;
  c.simulated_source = s.source;
  c.condition = m.condition;
  const Series m_l = m.series("F_L"), s_l = s.series("F_L");
  if (s_l.t.size() < 3)
    throw InputError(s.source, "simulated run has " + std::to_string(s_l.t.size()) + " samples",
                     "rerun the simulation with a save interval that gives the whole pull");
  c.shift = opt.align.max_shift > 0 ? estimate_shift(m_l, s_l, opt.align) : 0.0;

  auto optional_series = [&](const std::string& q) -> std::optional<Series> {
    if (!m.has(q)) return std::nullopt;
    return in_sim_clock(m.series(q), c.shift);
  };
  const auto m_c = optional_series("F_C"), m_eta = optional_series("eta");
  c.phases = find_phases(in_sim_clock(m_l, c.shift), m_c ? &*m_c : nullptr, m_eta ? &*m_eta : nullptr, opt.phases,
                         m.source);

  for (const auto& q : opt.channels) {
    if (!m.has(q) || !s.has(q)) continue;
    ChannelComparison ch;
    ch.quantity = q;
    const Series mq = in_sim_clock(m.series(q), c.shift), sq = s.series(q);
    std::vector<std::size_t> idx;
    for (std::size_t i = 0; i < mq.t.size(); ++i)
      if (mq.t[i] >= sq.t.front() && mq.t[i] <= sq.t.back()) idx.push_back(i);
    if (idx.size() < 3)
      throw InputError(m.source,
                       "overlaps the simulated run " + s.source + " in fewer than 3 samples of " + q +
                           " (after a shift of " + format_number("%.3f", c.shift) + " s)",
                       "simulate a time span that covers the measured pull");
    std::vector<double> t_ov;
    for (auto i : idx) t_ov.push_back(mq.t[i]);
    const std::vector<double> s_ov = resample(sq, t_ov);
    std::vector<double> diffs;
    for (std::size_t k = 0; k < idx.size(); ++k)
      if (t_ov[k] <= t_ov.front() + opt.offset_window_s || k == 0) diffs.push_back(mq.y[idx[k]] - s_ov[k]);
    const double offset = median(diffs);

    Series m_corr = mq;
    for (auto& v : m_corr.y) v -= offset;
    AlignOptions none = opt.align;
    none.max_shift = 0.0;
    none.baseline_samples = 0;
    ch.metrics = compare_curves(m_corr, sq, none);
    ch.metrics.shift = c.shift;
    ch.metrics.offset = offset;
    ch.measured.t = t_ov;
    for (auto i : idx) ch.measured.y.push_back(m_corr.y[i]);
    ch.simulated = Series{t_ov, s_ov};
    // Peaks from the curves smoothed as for the phases: the raw maximum of a noisy bench curve sits a few
    // noise sigmas above the force it measures, which would read as a model that is low at its peak.
    {
      const auto ms = smooth(ch.measured, opt.phases.smoothing_s), ss = smooth(ch.simulated, opt.phases.smoothing_s);
      const auto pm = static_cast<std::size_t>(std::max_element(ms.begin(), ms.end()) - ms.begin());
      const auto ps = static_cast<std::size_t>(std::max_element(ss.begin(), ss.end()) - ss.begin());
      auto& mt = ch.metrics;
      mt.peak_measured = ms[pm], mt.peak_simulated = ss[ps];
      mt.t_peak_measured = t_ov[pm], mt.t_peak_simulated = t_ov[ps];
      mt.peak_error = mt.peak_measured != 0 ? (mt.peak_simulated - mt.peak_measured) / std::abs(mt.peak_measured) : 0.0;
    }
    ch.noise = noise_sigma(m.channels.at(q));
    for (double v : ch.measured.y) ch.scale = std::max(ch.scale, std::abs(v));
    ch.phases = phase_errors(ch, c.phases, opt.phases.smoothing_s);
    c.channels.push_back(std::move(ch));
  }
  return c;
}

namespace {

ChannelSummary summarise(const std::string& q, const std::vector<const ChannelComparison*>& chs) {
  ChannelSummary s;
  s.quantity = q;
  s.curves = chs.size();
  const double n = static_cast<double>(chs.size());
  double se = 0, ns = 0, noise2 = 0;
  for (const auto* c : chs) {
    const auto& m = c->metrics;
    s.pearson_r += m.pearson_r / n;
    s.nrmse += m.nrmse / n;
    s.peak_error += m.peak_error / n;
    s.impulse_error += m.impulse_error / n;
    s.t_peak_measured += m.t_peak_measured / n;
    s.t_peak_simulated += m.t_peak_simulated / n;
    s.scale += c->scale / n;
    noise2 += c->noise * c->noise / n;
    se += m.rmse * m.rmse * static_cast<double>(m.samples);
    ns += static_cast<double>(m.samples);
  }
  s.rmse = ns > 0 ? std::sqrt(se / ns) : 0.0;
  s.noise = std::sqrt(noise2);
  for (Phase p : kPhases) {
    PhaseError agg;
    agg.phase = p;
    double se_p = 0, sb = 0, sm = 0, k = 0;
    for (const auto* c : chs)
      for (const auto& e : c->phases) {
        if (e.phase != p) continue;
        const double w = static_cast<double>(e.samples);
        se_p += e.rmse * e.rmse * w, sb += e.bias * w, sm += e.mean_measured * w;
        agg.samples += e.samples;
        agg.t_begin += e.t_begin, agg.t_end += e.t_end;
        agg.peak_measured += e.peak_measured, agg.peak_simulated += e.peak_simulated;
        agg.peak_error += e.peak_error;
        k += 1;
      }
    if (agg.samples == 0) continue;
    const double w = static_cast<double>(agg.samples);
    agg.rmse = std::sqrt(se_p / w), agg.bias = sb / w, agg.mean_measured = sm / w;
    agg.relative_bias = agg.mean_measured > 0 ? agg.bias / agg.mean_measured : 0.0;
    agg.t_begin /= k, agg.t_end /= k, agg.peak_measured /= k, agg.peak_simulated /= k, agg.peak_error /= k;
    s.phases.push_back(agg);
  }
  return s;
}

std::string window_text(double a, double b) {
  const char* f = (b - a) >= 0.05 ? "%.2f" : "%.3f";
  return format_number(f, a) + "-" + format_number(f, b) + " s";
}

std::string magnitude_text(const std::string& measure, double error, const std::string& unit) {
  if (measure == "mean_abs") return format_number("%.3g", std::abs(error)) + (unit.empty() ? "" : " " + unit);
  const double pct = 100.0 * std::abs(error);
  return format_number(pct < 9.95 ? "%.1f" : "%.0f", pct) + " %";
}

}  // namespace

namespace {

/// Whether the conditions differ in their clamp (then every label names it).
bool clamps_differ(const std::vector<Recording>& measured, const std::vector<Recording>& simulated) {
  std::vector<PullCondition> clamps;
  auto same_clamp = [](const PullCondition& a, const PullCondition& b) {
    return a.clamp_mode == b.clamp_mode && (a.clamp_mode != ClampMode::fixed_force || close(a.clamp_force, b.clamp_force));
  };
  for (const auto* set : {&measured, &simulated})
    for (const auto& r : *set)
      if (std::none_of(clamps.begin(), clamps.end(), [&](const auto& c) { return same_clamp(c, r.condition); }))
        clamps.push_back(r.condition);
  return clamps.size() > 1;
}

/// The simulated run of each measured curve (one run per condition); runs no curve needs go to
/// `res.unused_runs`.
std::vector<std::size_t> pair_runs(const std::vector<Recording>& measured,
                                   const std::vector<Recording>& simulated, CompareResult& res) {
  for (std::size_t i = 0; i < simulated.size(); ++i)
    for (std::size_t j = i + 1; j < simulated.size(); ++j)
      if (simulated[i].condition == simulated[j].condition)
        throw InputError(at_line(simulated[j].source, simulated[j].condition_line),
                         "simulates the same condition (" + simulated[j].condition.label(true) + ") as " +
                             simulated[i].source,
                         "pass one run per condition");

  std::vector<bool> used(simulated.size(), false);
  std::vector<std::size_t> pair(measured.size());
  for (std::size_t i = 0; i < measured.size(); ++i) {
    const auto& m = measured[i];
    std::size_t k = simulated.size();
    for (std::size_t j = 0; j < simulated.size(); ++j)
      if (simulated[j].condition == m.condition) k = j;
    if (k == simulated.size()) {
      std::string have;
      for (const auto& s : simulated) have += (have.empty() ? "" : "; ") + s.condition.label(true) + " (" + s.source + ")";
      throw InputError(at_line(m.source, m.condition_line),
                       "measured at " + m.condition.label(true) + " but no simulated run has this condition (runs: " +
                           (have.empty() ? "none" : have) + ")",
                       "run the pull simulation at " + m.condition.label(true) +
                           " and pass its run folder, or leave this measured file out");
    }
    used[k] = true;
    pair[i] = k;
  }
  for (std::size_t j = 0; j < simulated.size(); ++j)
    if (!used[j]) res.unused_runs.push_back(simulated[j].source);
  return pair;
}

/// A phase's error described by its natural measure (see the file's head), scored by its RMSE over the
/// channel's scale.
Failure phase_failure(const PhaseError& e, const ChannelSummary& sum, std::size_t ci,
                      const std::string& label, const CompareOptions& opt) {
  const std::string& q = sum.quantity;
  const std::string unit = q.rfind("F_", 0) == 0 ? "N" : "";
  Failure f;
  f.condition = ci;
  f.quantity = sum.quantity;
  f.phase = e.phase;
  f.t_begin = e.t_begin, f.t_end = e.t_end;
  if (e.phase == Phase::breakout)
    f.measure = "peak", f.error = e.peak_error;
  else if (e.mean_measured >= 0.1 * sum.scale)
    f.measure = "mean", f.error = e.relative_bias;
  else
    f.measure = "mean_abs", f.error = e.bias;
  f.rmse = e.rmse;
  f.score = e.rmse / sum.scale;
  f.beyond_noise = e.rmse > opt.noise_factor * sum.noise && f.score > opt.min_score;
  f.text = std::string(phase_name(e.phase)) + (q == "F_L" ? "" : " " + q) + " " +
           (f.measure == "peak" ? "peak" : "mean") + " " + magnitude_text(f.measure, f.error, unit) + " " +
           (f.error < 0 ? "low" : "high") + " at " + label + ", " + window_text(f.t_begin, f.t_end);
  return f;
}

/// Each condition's channels summarised over its curves, and the failures of their phases.
void summarise_conditions(const CompareOptions& opt, CompareResult& res) {
  for (std::size_t ci = 0; ci < res.conditions.size(); ++ci) {
    auto& cs = res.conditions[ci];
    for (const auto& q : opt.channels) {
      std::vector<const ChannelComparison*> chs;
      for (auto k : cs.curves)
        if (const auto* ch = res.curves[k].channel(q)) chs.push_back(ch);
      if (chs.empty()) continue;
      cs.channels.push_back(summarise(q, chs));
      const ChannelSummary& sum = cs.channels.back();
      for (const auto& e : sum.phases) {
        if (e.samples < 3 || sum.scale <= 0) continue;
        res.failures.push_back(phase_failure(e, sum, ci, cs.label, opt));
      }
    }
  }
}

}  // namespace

CompareResult compare_recordings(const std::vector<Recording>& measured,
                                 const std::vector<Recording>& simulated, const CompareOptions& opt) {
  CompareResult res;
  const bool with_clamp = clamps_differ(measured, simulated);
  const std::vector<std::size_t> pair = pair_runs(measured, simulated, res);
  // Curves grouped by condition (ascending), measured order kept within a condition.
  std::vector<std::size_t> order(measured.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return measured[a].condition < measured[b].condition; });
  for (std::size_t i : order) {
    res.curves.push_back(compare_curve(measured[i], simulated[pair[i]], opt));
    const auto& cond = measured[i].condition;
    if (res.conditions.empty() || !(res.conditions.back().condition == cond)) {
      ConditionSummary cs;
      cs.condition = cond;
      cs.label = cond.label(with_clamp);
      cs.simulated_source = simulated[pair[i]].source;
      res.conditions.push_back(std::move(cs));
    }
    res.conditions.back().curves.push_back(res.curves.size() - 1);
  }
  summarise_conditions(opt, res);
  std::stable_sort(res.failures.begin(), res.failures.end(), [](const Failure& a, const Failure& b) {
    if (a.beyond_noise != b.beyond_noise) return a.beyond_noise;
    return a.score > b.score;
  });
  if (res.failures.empty()) {
    res.verdict = "no phase had samples to compare";
  } else if (res.failures.front().beyond_noise) {
    res.verdict = res.failures.front().text;
  } else {
    res.verdict = "matches within the measurement noise (largest: " + res.failures.front().text + ")";
  }
  return res;
}

}  // namespace plantdem::analysis
