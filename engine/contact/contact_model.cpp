#include "engine/contact/contact_model.hpp"

#include "engine/core/error.hpp"

namespace sdem {

const std::vector<std::string>& normal_law_names() {
  static const std::vector<std::string> names = {std::string(HertzNormal::kName), std::string(RoughGwNormal::kName)};
  return names;
}

ContactModel make_contact_model(const std::string& normal, RoughCoefficients coefficients, bool rolling,
                                const std::string& field) {
  ContactModel model;
  if (normal == HertzNormal::kName) {
    model.normal = HertzNormal{};
  } else if (normal == RoughGwNormal::kName) {
    RoughGwNormal law;
    law.source = coefficients;
    model.normal = law;
  } else {
    std::string list;
    for (const std::string& n : normal_law_names()) list += (list.empty() ? "" : " or ") + n;
    throw InputError(field + ": unknown normal law '" + normal + "'; use " + list);
  }
  if (rolling) model.rolling = SpringRolling{};
  return model;
}

}  // namespace sdem
