// Paper Tables 1-2 for the soil bin; see taro_defaults.hpp for the sources and the X5 reading.
#include "pull/taro_defaults.hpp"

#include <cmath>

namespace plantdem::pull {

Material paper_soil_material() { return {"soil", 2.60e3, 7.50e7, 0.5}; }
Material paper_steel_material() { return {"steel", 7.80e3, 2.78e11, 0.3}; }

std::vector<Interaction> paper_interactions() {
  return {{"petiole", "steel", 0.1487, 0.6135, 0.3262}, {"petiole", "soil", 0.1128, 0.7054, 0.4107},
          {"petiole", "petiole", 0.3183, 0.5583, 0.4267}, {"corm", "petiole", 0.0891, 0.6073, 0.4896},
          {"corm", "steel", 0.2769, 0.2473, 0.3404},     {"corm", "soil", 0.2256, 0.4457, 0.293},
          {"corm", "corm", 0.3257, 0.7587, 0.6187},       {"soil", "soil", 0.1230, 0.3853, 0.2670},
          // Table 2 has no soil-steel row; the peer decks use the soil's own values against the walls.
          {"soil", "steel", 0.1230, 0.3853, 0.2670}};
}

double moisture_contact_radius(double radius, double moisture, double material_density) {
  return radius * std::cbrt((kWaterDensity + moisture * material_density) / kWaterDensity);
}

}  // namespace plantdem::pull
