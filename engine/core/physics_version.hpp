#pragma once
/// The physics identity of this build: a version of the contact laws, the integrator and the
/// laboratory's procedures. Bump it in any change that alters results on purpose (a law, a
/// default, the integrator); a result database records it, and sdem refuses to resume or merge
/// across two identities (docs/RELIABILITY.md). Changes that keep every result bit for bit (speed,
/// refactoring) keep it.
namespace sdem {

/// 1: sdem 0.1. 2: incremental tangential spring (Thornton et al.), true strain rate for the
/// inertial number and a constant true rate as the default loading (issue 17). 3: the isotropic
/// stage's compression rate capped by max_inertial_number (1e-3), loading legs land on their final
/// strain, the overlap guard counts wall contacts too (issue 12). 4: the automatic time step counts
/// the tangential-rotational and rolling modes and follows the contacts every kTimeStepCheckEvery
/// steps (issue 13). 5: the sphere pairs are ordered by the law's case within blocks at each
/// rebuild (issue 15): each contact's results are the same bits, each sphere's sum of them runs in
/// another order (round-off; tests/engine/test_case_order.cpp). 6: the rough law's polynomials in
/// Horner form with fused multiply-adds (one rounding per step instead of two, in every build),
/// cases II and III ordered apart (issue 15, sixth part). 7: the default loading rate follows the
/// mean stress so that I stays at max_inertial_number along every loading and unloading leg, not
/// only at its start (issue 34). 8: the automatic time step re-evaluated every 100 steps (was
/// 1000), so that a time_step_safety up to 0.5 stays stable as the contacts stiffen (issue 34,
/// item 3; the default stays 0.2). 9: the servos' gain per unit of time, not per step: a step
/// removes relaxation x time_step_safety / 0.2 of the stress error (at most all of it), the same
/// bits at the default 0.2, a faster servo in steps above it (issue 34, item 3).
inline constexpr int kPhysicsVersion = 9;

}  // namespace sdem
