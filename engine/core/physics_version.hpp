#pragma once
/// The physics identity of this build: a version of the contact laws, the integrator and the
/// laboratory's procedures. Bump it in any change that alters results on purpose (a law, a
/// default, the integrator); a result database records it, and sdem refuses to resume or merge
/// across two identities (docs/RELIABILITY.md). Changes that keep every result bit for bit (speed,
/// refactoring) keep it.
namespace sdem {

inline constexpr int kPhysicsVersion = 1;

}  // namespace sdem
