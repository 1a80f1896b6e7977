#pragma once
/// The physics identity of this build: a version of the contact laws, the integrator and the
/// laboratory's procedures. Bump it in any change that alters results on purpose (a law, a
/// default, the integrator); a result database records it, and sdem refuses to resume or merge
/// across two identities (docs/RELIABILITY.md). Changes that keep every result bit for bit (speed,
/// refactoring) keep it.
namespace sdem {

/// 1: sdem 0.1. 2: incremental tangential spring (Thornton et al.), true strain rate for the
/// inertial number and a constant true rate as the default loading (issue 17).
inline constexpr int kPhysicsVersion = 2;

}  // namespace sdem
