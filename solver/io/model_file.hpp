#pragma once
// The model file: one HDF5 file holding everything a DEM run needs, with provenance.
// Layout and versioning are documented in docs/model-format.md; kSchemaVersion changes whenever a
// reader of the previous version could misread a file of the new one.
#include <filesystem>

#include "solver/model.hpp"

namespace plantdem::io {

inline constexpr int kModelSchemaVersion = 1;
inline constexpr const char* kModelFormatName = "plantdem-model";

/// Writes atomically (temporary file in the target folder, renamed when complete).
void write_model(const std::filesystem::path& file, const Model& model);

/// Reads a model file; throws InputError naming the file and field for a file that is not a plantdem
/// model or has another schema version.
Model read_model(const std::filesystem::path& file);

}  // namespace plantdem::io
