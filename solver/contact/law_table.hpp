#pragma once
// The one table of contact laws. A law is named here once (a kernel per law, its own file); the scenario
// parser maps names through this table and the force loop dispatches on the enum in exactly one place
// (solver/contact/pair_force.hpp). Adding a law: its kernel file, one row below, one case in
// pair_force.hpp, one validation case.
#include <array>
#include <optional>
#include <string_view>

namespace plantdem::dem {

/// Normal-force law of a contact; tangential (Mindlin, Coulomb-limited) and rolling (CDT) slots apply
/// to every law. Parallel bonds are a separate per-pair element (solver/contact/parallel_bond.hpp).
enum class ContactLaw : unsigned char {
  hertz_mindlin,      ///< Hertz-Mindlin (no slip), EDEM damping: solver/contact/hertz_mindlin.hpp
  hertz_mindlin_jkr,  ///< Hertz-Mindlin with JKR cohesion: solver/contact/jkr.hpp
};

struct ContactLawEntry {
  std::string_view name;       ///< scenario key
  ContactLaw law;
  std::string_view reference;  ///< the paper the kernel follows
};

inline constexpr std::array<ContactLawEntry, 2> kContactLaws = {{
    {"hertz_mindlin", ContactLaw::hertz_mindlin,
     "Hertz (1882); Mindlin (1949); damping as in the EDEM theory manual (Tsuji et al. 1992 form)"},
    {"hertz_mindlin_jkr", ContactLaw::hertz_mindlin_jkr,
     "Johnson, Kendall & Roberts (1971), Proc. R. Soc. A 324:301; EDEM theory manual"},
}};

inline std::optional<ContactLaw> contact_law_from_name(std::string_view name) {
  for (const auto& e : kContactLaws)
    if (e.name == name) return e.law;
  return std::nullopt;
}

inline std::string_view contact_law_name(ContactLaw law) {
  for (const auto& e : kContactLaws)
    if (e.law == law) return e.name;
  return "unknown";
}

}  // namespace plantdem::dem
