#pragma once
// The DEM pull as the calibration's curve model: every job is one pull of the plant with the job's
// parameters (pull::Variant) at the job's condition, through pull::simulate (parallel on the cores,
// with its on-disk cache of finished pulls: what lets an interrupted calibration resume mid-batch).
#include <filesystem>
#include <string>
#include <vector>

#include "calibration/evaluator.hpp"
#include "pull/simulate.hpp"

namespace plantdem::calibration {

/// pull::model_params() with the plant's own values (quick or paper bin).
std::vector<ParamInfo> pull_params(const Model& plant, bool quick);

class SimModel : public CurveModel {
 public:
  /// `plant_key` names the plant's content (e.g. its SHA-256) for the resume context; `bed_cache` holds
  /// settled beds (empty: pull::default_bed_cache()).
  SimModel(const Model& plant, std::string plant_where, std::string plant_key, bool quick,
           std::filesystem::path cache_dir, int threads, pull::Progress progress,
           std::filesystem::path bed_cache = {});
  std::vector<analysis::Recording> run(const std::vector<Job>& jobs) const override;
  std::string key() const override { return "model=" + plant_key_; }
  /// The pull jobs the calibration jobs become (checked by pull::simulate before any runs).
  std::vector<pull::SimJob> sim_jobs(const std::vector<Job>& jobs) const;

 private:
  const Model* plant_;
  std::string where_, plant_key_;
  bool quick_;
  pull::SimOptions opt_;
};

}  // namespace plantdem::calibration
