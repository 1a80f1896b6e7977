#pragma once
/// The registration table of contact laws, and the contact model assembled from them. Dispatch
/// happens once per force loop (std::visit around a templated kernel), never per contact.
///
/// Adding a normal law: write contact/<law>.hpp (a type satisfying NormalLawType, normal.hpp),
/// add it to NormalLaws below, and add it to the law property tests (tests/engine/test_laws.cpp).
/// Its parameters reach studies through its Params::for_each_parameter (the study reader visits it
/// under "contact", ensemble/study/reader.cpp; docs/STUDY.md lists them from it).
#include "engine/contact/hertz.hpp"
#include "engine/contact/rolling.hpp"
#include "engine/contact/rough_gw.hpp"

#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace sdem {

/// A list of laws: the variant of the laws and the variant of their parameters.
template <class... L>
struct LawTable {
  static_assert((NormalLawType<L> && ...), "every normal law satisfies NormalLawType (contact/normal.hpp)");
  using Law = std::variant<L...>;
  using Params = std::variant<typename L::Params...>;
  static constexpr std::string_view kNames[] = {L::kName...};
};

/// The normal laws sdem knows: one entry per law.
using NormalLaws = LawTable<HertzNormal, RoughGwNormal>;

using NormalLaw = NormalLaws::Law;
using NormalLawParams = NormalLaws::Params;
using RollingLaw = std::variant<NoRolling, SpringRolling>;

/// The names of the normal laws, as studies and the command line use them.
const std::vector<std::string>& normal_law_names();
/// The name of the law these parameters belong to.
std::string_view law_name(const NormalLawParams& params);
/// The default parameters of the law named `name` (InputError naming `field` otherwise).
NormalLawParams default_law_params(const std::string& name, const std::string& field);
/// The law's checks of these parameters without building it (InputError naming `where`/field).
void validate_law_params(const NormalLawParams& params, const std::string& where);
/// The law for these parameters (validated; InputError naming `where`/field).
NormalLaw make_normal_law(const NormalLawParams& params, const std::string& where = "contact");

struct ContactModel {
  NormalLaw normal = HertzNormal{};
  RollingLaw rolling = NoRolling{};

  /// How far beyond touching [m] the normal law acts for a pair of roughness sigma [m].
  double reach(double roughness) const {
    return std::visit([roughness](const auto& law) { return law.reach(roughness); }, normal);
  }
  /// Whether the normal law needs sigma per pair.
  bool uses_roughness() const {
    return std::visit([](const auto& law) { return std::decay_t<decltype(law)>::kUsesRoughness; }, normal);
  }
  bool has_rolling() const { return std::holds_alternative<SpringRolling>(rolling); }
};

/// The contact model for these law parameters, with optional rolling resistance.
ContactModel make_contact_model(const NormalLawParams& params, bool rolling, const std::string& where = "contact");
/// The same with the default parameters of the law named `normal`.
ContactModel make_contact_model(const std::string& normal, bool rolling, const std::string& field);

}  // namespace sdem
