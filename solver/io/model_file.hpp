#pragma once
// The model file: one HDF5 file holding everything a DEM run needs, with provenance.
// Layout and versioning are documented in docs/model-format.md; kSchemaVersion changes whenever a
// reader of the previous version could misread a file of the new one.
#include <filesystem>

#include "solver/model.hpp"

namespace plantdem::io {

/// Version 2 adds the plant assembly (Model::plant). Version-1 files (corm templates only) are still
/// read, with an empty plant. Version 3 adds the effects the model carries (Model::effects, group
/// /effects); files of versions 1-2 are read with no effects. The version was raised because a
/// version-2 reader would silently run a version-3 model without its effects.
inline constexpr int kModelSchemaVersion = 3;
inline constexpr int kOldestReadableModelSchemaVersion = 1;
inline constexpr const char* kModelFormatName = "plantdem-model";

/// Writes atomically (temporary file in the target folder, renamed when complete).
void write_model(const std::filesystem::path& file, const Model& model);

/// Reads a model file; throws InputError naming the file and field for a file that is not a plantdem
/// model or has another schema version.
Model read_model(const std::filesystem::path& file);

/// Writes an XDMF 3 sidecar that lets ParaView show the plant stored in `h5_file`: one grid of
/// particles (Polyvertex, with radius, contact radius, density, organ, material, clump) and one of bonds
/// (Polyline cells of two particles, with bond radius and kind). The heavy arrays stay in the HDF5
/// file; the sidecar references them by a path relative to its own folder, so keep the two together.
void write_model_xdmf(const std::filesystem::path& xdmf_file, const std::filesystem::path& h5_file,
                      const Model& model);

}  // namespace plantdem::io
