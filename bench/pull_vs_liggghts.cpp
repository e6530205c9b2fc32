// The pull-out force cross-check (crosscheck/liggghts_crosscheck.hpp) as a program: a rigid corm pulled
// out of a settled bed in plantdem's engine and in LIGGGHTS-PUBLIC 3.8 from the same positions and
// parameters; prints both peaks, their difference, Pearson's r, wall times and, with --csv, both curves.
//   plantdem_pull_vs_liggghts [--bed small|quick|paper] [--peers DIR] [--cut M] [--speed V]
//       [--relax T] [--ramp T] [--window T] [--cache DIR] [--work DIR] [--csv FILE] [--liggghts EXE]
// --bed small|quick: crosscheck_size() (crosscheck/liggghts_crosscheck.hpp), settled by plantdem around
//   the held corm (cached in --cache). --bed paper: the peer decks' settled 37,875-sphere bed
//   (PEERS/common/settled.data), the corm inserted at the trough centre, its top 10 mm under the measured
//   surface, every overlapping soil sphere removed; time step 4.6 % of the Rayleigh step (paper).
//   --cut M keeps only an M x M column of it around the centre (side walls at the cut).
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>

#include "crosscheck/liggghts_crosscheck.hpp"
#include "solver/atomic_file.hpp"
#include "solver/error.hpp"
#include "solver/scenario/scenario.hpp"

int main(int argc, char** argv) {
  using namespace plantdem;
  using namespace plantdem::pull;
  std::string bed_kind = "quick", peers, cache = "/tmp/plantdem-bench-beds",
              work = "/tmp/plantdem-pull-vs-liggghts";
  std::string csv, exe = "liggghts";
  CrosscheckSpec spec;
  bool relax_set = false;
  double cut = 0.0;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    auto next = [&]() -> std::string {
      if (k + 1 >= argc) {
        std::cerr << a << ": needs a value\n";
        std::exit(2);
      }
      return argv[++k];
    };
    if (a == "--bed")
      bed_kind = next();
    else if (a == "--peers")
      peers = next();
    else if (a == "--cut")
      cut = std::atof(next().c_str());
    else if (a == "--speed")
      spec.speed = std::atof(next().c_str());
    else if (a == "--relax") {
      spec.relax_time = std::atof(next().c_str());
      relax_set = true;
    } else if (a == "--ramp")
      spec.ramp_time = std::atof(next().c_str());
    else if (a == "--window")
      spec.window = std::atof(next().c_str());
    else if (a == "--cache")
      cache = next();
    else if (a == "--work")
      work = next();
    else if (a == "--csv")
      csv = next();
    else if (a == "--liggghts")
      exe = next();
    else {
      std::cerr << "unknown argument " << a << "\n";
      return 2;
    }
  }
  try {
    if (!liggghts_available(exe))
      throw InputError(exe, "not found on PATH", "install the Debian package liggghts");
    Model corm = corm_only_plant();
    CrosscheckBed bed;
    if (bed_kind == "quick" || bed_kind == "small") {
      const CrosscheckSize size = crosscheck_size(bed_kind);
      const BinConfig& cfg = size.bin;
      corm = corm_only_plant(size.corm);
      spec.rayleigh_fraction = cfg.rayleigh_fraction;
      const SettledBed sb = prepare_bed(corm, cfg, cache, "corm_only_plant",
                                        [](const std::string& s) { std::cerr << s << "\n"; });
      bed = crosscheck_bed(corm, sb, cfg.trough);
    } else if (bed_kind == "paper") {
      if (peers.empty())
        throw InputError("--peers", "is required with --bed paper", "pass the peer deck folder");
      const BinConfig cfg = paper_bin();
      spec.rayleigh_fraction = cfg.rayleigh_fraction;
      if (!relax_set) spec.relax_time = 0.02;
      const auto atoms = scenario::read_lammps_granular_data(std::string(peers) + "/common/settled.data");
      std::vector<Vec3> x;
      std::vector<double> r;
      TroughSpec trough = cfg.trough;
      std::string source = "peers/common/settled.data";
      if (cut > 0.0) {
        // A square column of the settled bed around the centre, moved to start at x = y = 0; the new
        // side walls stand where the cut is (the relax lets the cut faces settle against them).
        if (cut > trough.length || cut > trough.width) throw InputError("--cut", "wider than the trough", "");
        const double x0 = 0.5 * (trough.length - cut), y0 = 0.5 * (trough.width - cut);
        trough.length = trough.width = cut;
        source += " cut to " + std::to_string(cut) + " m square";
        for (const auto& at : atoms) {
          const double rr = 0.5 * at.diameter;
          const Vec3 p = at.x - Vec3(x0, y0, 0.0);
          if (p.x() - rr < 0 || p.y() - rr < 0 || p.x() + rr > cut || p.y() + rr > cut) continue;
          x.push_back(p);
          r.push_back(rr);
        }
      } else {
        for (const auto& at : atoms) {
          x.push_back(at.x);
          r.push_back(0.5 * at.diameter);
        }
      }
      const double surface = measure_surface(x, r, trough);
      bed = insert_corm(corm, x, r, trough, Vec3(0.5 * trough.length, 0.5 * trough.width, surface), source);
    } else {
      throw InputError("--bed", "is '" + bed_kind + "'", "use quick or paper");
    }
    const CrosscheckPlan plan = crosscheck_plan(corm, bed, spec);
    std::cerr << "bed: " << bed.source << "; " << bed.soil_x.size() << " soil + " << bed.corm_x.size()
              << " corm spheres; dt " << plan.dt << " s, relax " << plan.relax_steps << " + pull "
              << plan.pull_steps << " steps, window " << plan.window_steps << " steps\n";
    const ForceCurve lig = run_liggghts_crosscheck(bed, plan, spec, work, exe);
    std::cerr << "liggghts: " << lig.wall_seconds << " s wall\n";
    const ForceCurve pdm = run_plantdem_crosscheck(corm, bed, plan, spec);
    std::cerr << "plantdem: " << pdm.wall_seconds << " s wall\n";
    const CrosscheckResult r = compare_crosscheck(pdm, lig);
    const CrosscheckResult after = compare_crosscheck(pdm, lig, spec.ramp_time);
    if (!csv.empty()) {
      std::ostringstream o;
      o << "# pull-out force F = -F_z of the soil on the corm, window means; bed: " << bed.source << "\n";
      o << "time_s,plantdem_N,liggghts_N\n";
      for (size_t i = 0; i < pdm.t.size() && i < lig.t.size(); ++i)
        o << pdm.t[i] << ',' << pdm.f[i] << ',' << lig.f[i] << '\n';
      write_text_atomically(csv, o.str());
    }
    std::printf(
        "# pull-out cross-check, bed %s: %zu soil spheres (%d removed for the corm), %zu corm spheres\n",
        bed_kind.c_str(), bed.soil_x.size(), bed.removed, bed.corm_x.size());
    std::printf("# speed %.3g m/s, dt %.4g s, %ld relax + %ld pull steps, window %ld steps\n", spec.speed,
                plan.dt, plan.relax_steps, plan.pull_steps, plan.window_steps);
    std::printf("peak_plantdem_N = %.4g\n", r.peak_plantdem);
    std::printf("peak_liggghts_N = %.4g\n", r.peak_liggghts);
    std::printf("t_peak_plantdem_s = %.4g\n", r.t_peak_plantdem);
    std::printf("t_peak_liggghts_s = %.4g\n", r.t_peak_liggghts);
    std::printf("peak_difference = %.4f\n", r.peak_difference);
    std::printf("pearson_r = %.4f\n", r.pearson_r);
    std::printf("samples = %zu (until %.4g s)\n", r.samples, r.t_end);
    std::printf("pearson_r_after_ramp = %.4f\n", after.pearson_r);
    std::printf("peak_plantdem_after_ramp_N = %.4g\n", after.peak_plantdem);
    std::printf("peak_liggghts_after_ramp_N = %.4g\n", after.peak_liggghts);
    std::printf("wall_plantdem_s = %.2f\n", pdm.wall_seconds);
    std::printf("wall_liggghts_s = %.2f\n", lig.wall_seconds);
    std::printf("verdict = %s\n", r.peak_difference <= 0.15 && r.pearson_r >= 0.8 ? "agree" : "differ");
  } catch (const InputError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 3;
  }
  return 0;
}
