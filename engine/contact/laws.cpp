#include "engine/contact/laws.hpp"

#include "engine/core/error.hpp"

namespace sdem {

namespace {

template <std::size_t I = 0>
NormalLawParams params_by_name(const std::string& name) {
  if constexpr (I == std::size(NormalLaws::kNames)) {
    return {};
  } else {
    if (name == NormalLaws::kNames[I]) return NormalLawParams(std::in_place_index<I>);
    return params_by_name<I + 1>(name);
  }
}

// The law at the parameters' index of the table (a law may name its errors after `where`).
template <std::size_t I = 0>
NormalLaw law_from(const NormalLawParams& p, const std::string& where) {
  if constexpr (I + 1 < std::variant_size_v<NormalLaw>) {
    if (p.index() != I) return law_from<I + 1>(p, where);
  }
  using Law = std::variant_alternative_t<I, NormalLaw>;
  const auto& params = std::get<I>(p);
  if constexpr (std::is_constructible_v<Law, decltype(params), const std::string&>)
    return NormalLaw(std::in_place_index<I>, params, where);
  else
    return NormalLaw(std::in_place_index<I>, params);
}

template <std::size_t I = 0>
void validate_at(const NormalLawParams& p, const std::string& where) {
  if constexpr (I + 1 < std::variant_size_v<NormalLaw>) {
    if (p.index() != I) return validate_at<I + 1>(p, where);
  }
  std::variant_alternative_t<I, NormalLaw>::validate(std::get<I>(p), where);
}

}  // namespace

void validate_law_params(const NormalLawParams& params, const std::string& where) { validate_at(params, where); }

const std::vector<std::string>& normal_law_names() {
  static const std::vector<std::string> names(std::begin(NormalLaws::kNames), std::end(NormalLaws::kNames));
  return names;
}

std::string_view law_name(const NormalLawParams& params) { return NormalLaws::kNames[params.index()]; }

NormalLawParams default_law_params(const std::string& name, const std::string& field) {
  for (const std::string& n : normal_law_names())
    if (n == name) return params_by_name(name);
  std::string list;
  for (const std::string& n : normal_law_names()) list += (list.empty() ? "" : " or ") + n;
  throw InputError(field + ": unknown normal law '" + name + "'; use " + list);
}

NormalLaw make_normal_law(const NormalLawParams& params, const std::string& where) { return law_from(params, where); }

ContactModel make_contact_model(const NormalLawParams& params, bool rolling, const std::string& where) {
  ContactModel model;
  model.normal = make_normal_law(params, where);
  if (rolling) model.rolling = SpringRolling{};
  return model;
}

ContactModel make_contact_model(const std::string& normal, bool rolling, const std::string& field) {
  return make_contact_model(default_law_params(normal, field), rolling);
}

}  // namespace sdem
