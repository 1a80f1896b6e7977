#pragma once
/// Snapshots for ParaView (docs/DATABASE.md, "VTK snapshots"): VTK XML PolyData, binary (base64,
/// each array with its UInt64 byte count), one file per kind and snapshot, written whole
/// (temporary file, then rename):
///   STEM_spheres.vtp   a point per sphere (its centre, wrapped into the periodic cell): id,
///                      radius, roughness, velocity, force;
///   STEM_contacts.vtp  a line per sphere pair in the law's reach (the contacts the case shares
///                      count) between the two centres; a pair across a periodic boundary is two
///                      segments inside the cell, each from one centre to the boundary, with the
///                      same contact_id. Cell data: contact_id, first, second (sphere ids),
///                      normal_force, tangential_force [N], overlap [m], delta_over_sigma (NaN
///                      where sigma is 0), law_case (1, 2, 3: I, II, III), carries_force (F_n > 0),
///                      sliding (|F_t| at the Coulomb limit);
///   STEM_walls.vtp     a line per wall contact in reach, from the sphere's centre to the wall:
///                      the same data, second = the wall's index;
///   STEM_cell.vtp      the sample box's twelve edges.
/// A collection (`.pvd`) lists a realisation's snapshots by strain, so ParaView plays the series.
#include "engine/state.hpp"

#include <string>
#include <vector>

namespace sdem {

/// What a snapshot holds.
struct SnapshotCounts {
  std::size_t spheres = 0;
  std::size_t contacts = 0;              ///< sphere pairs in reach (distinct contact ids)
  std::size_t segments = 0;              ///< their lines (two for a pair across a periodic boundary)
  std::size_t wall_contacts = 0;         ///< sphere-wall contacts in reach
  std::array<std::size_t, 3> by_case{};  ///< sphere pairs in reach in case I, II, III
};

/// The four files of one snapshot of `s`, named STEM_spheres.vtp, STEM_contacts.vtp,
/// STEM_walls.vtp and STEM_cell.vtp. RunFailure when one cannot be written.
SnapshotCounts write_snapshot(const State& s, const std::string& stem, const std::string& title);

/// One snapshot in a collection: its strain (the time ParaView shows) and its stem.
struct SnapshotEntry {
  double strain = 0.0;
  std::string stem;  ///< the file names' stem, relative to the collection's directory
};
/// The collection `pvd` (rewritten whole): every entry's four files, by strain, as parts
/// spheres, contacts, walls, cell.
void write_collection(const std::string& pvd, const std::vector<SnapshotEntry>& entries);

/// The snapshots of a realisation already in `directory` (its files STEM_spheres.vtp whose STEM
/// starts with `prefix`), with the strain each stem ends in ("..._0.0100"): what a resumed
/// realisation's collection lists besides its new ones.
std::vector<SnapshotEntry> snapshots_in(const std::string& directory, const std::string& prefix);

}  // namespace sdem
