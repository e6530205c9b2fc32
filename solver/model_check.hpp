#pragma once
// The values of a model checked as any input is: a model file read back may have been written by
// another tool, edited, or damaged, and a NaN radius or a bond to a particle that is not there would
// otherwise surface much later as a plant of NaN particles or an allocation of absurd size.
#include <string>

#include "solver/model.hpp"

namespace plantdem {

/// Throws InputError naming `where` (the file) and the field ("/plant/particles row 12: radius") for:
/// a non-finite number anywhere; a radius, volume, mass or density that is not positive; a Poisson ratio
/// outside (-1, 0.5]; a Young's modulus that is not positive; a restitution outside (0, 1]; a negative
/// friction, bond stiffness or strength; an index (material, organ, clump, template sphere, bond
/// particle, bond kind) out of range; a bond of a particle with itself; a clump orientation that is not
/// a unit quaternion.
void check_model_values(const Model& model, const std::string& where);

}  // namespace plantdem
