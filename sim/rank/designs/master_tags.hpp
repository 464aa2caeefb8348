#pragma once
// The master designs' MPI tags (master_design.hpp), apart from the design so that their facts, which
// the front end compiles without MPI, can name them.

namespace gisim {

// Offsets in the design's block of MPI tags (common/design_catalogue.hpp).
enum PhysicalTag : int {
  kTagPhysicalPhotons,   // master -> slave: the photons entering its leaf
  kTagPhysicalEndFrame,  // master -> slave, no payload
  kTagPhysicalBounced,   // slave -> master: the photons that left its leaf
  kTagPhysicalHits,      // slave -> master: its round report and hits
  kPhysicalTags,
};

}  // namespace gisim
