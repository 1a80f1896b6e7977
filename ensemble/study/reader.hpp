#pragma once
/// Reading and writing studies. The reader tracks the JSON pointer of every value, collects every
/// error (not only the first), refuses unknown keys and says how to fix each problem:
/// `/particles/radius/relative_sd: must be in [0, 1) (got 1.3)`.
#include "ensemble/study/study.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace sdem {

/// Limits of a study (docs/RELIABILITY.md): every one refused with its pointer.
inline constexpr std::size_t kMaxStudyBytes = 16u << 20;            ///< a study file [bytes]
inline constexpr std::int64_t kMaxCases = 100'000;                  ///< cases of the sweep
inline constexpr std::int64_t kMaxRealisationsTotal = 100'000'000;  ///< cases x realisations
inline constexpr double kMaxRecordsPerStage = 1e6;                  ///< grid points of one loading stage

/// The cases of the sweep (Cartesian product, first parameter slowest), each a full spec, and
/// their parameter values as a JSON object {path: value}.
struct StudyCase {
  int index = 0;
  nlohmann::json parameters = nlohmann::json::object();
  StudySpec spec;
};

/// Parses a study; appends one message per problem to `errors` (the spec is meaningful only when
/// none were added).
StudySpec parse_study(const nlohmann::json& doc, std::vector<std::string>& errors);

/// Reads and validates a study file, then every case of its sweep; InputError listing every
/// problem (one per line) if there is any.
/// With `cases`, the cases of the sweep too (expanded once, as the validation needs them).
StudySpec read_study_file(const std::string& path, std::vector<StudyCase>* cases = nullptr);
/// The same for a study's text; `source` names it in messages.
StudySpec read_study_text(const std::string& text, const std::string& source, std::vector<StudyCase>* cases = nullptr);

/// The normalised study: every key, defaults filled in. parse(to_json(spec)) == spec.
nlohmann::json to_json(const StudySpec& spec);

/// A normalised study as a database stores it (to_json(spec).dump()), in today's form. In sdem
/// 0.1's first databases the rough law's mu, asperity_density and asperity_radius were keys of /material and
/// /wall_material: they move to /contact (dropped for the hertz law, with its unused
/// coefficients). A database written then resumes and merges with today's sdem (the physics is
/// the same, bit for bit).
std::string upgrade_stored_study(const std::string& text);

/// The cases of the sweep, each validated (InputError listing every problem, each with its case).
/// A case whose sweep changes the normal law gets that law's defaults for the parameters the
/// study does not give.
std::vector<StudyCase> expand_cases(const StudySpec& spec);

/// A JSON pointer as one token of another pointer (RFC 6901: ~ -> ~0, / -> ~1).
std::string escape_pointer_token(const std::string& s);

}  // namespace sdem
