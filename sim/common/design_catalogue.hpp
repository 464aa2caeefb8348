#pragma once
// What each frame-cycle design is, as both programs need it: the front end to check a scenario and
// write the README's design table, the rank program to build the design and give it its MPI tags.
// Each implementation file (sim/rank/designs/*.cpp, sim/rank/traffic/*.cpp) states its facts in a
// function of its own, compiled into the front end alone (GISIM_DESIGN_FACTS_ONLY: no MPI) and into
// the rank program with the design; the list of those files is one CMake list (GISIM_DESIGNS), from
// which the build writes the table this catalogue reads. A new design is one file and one line.
#include <string>
#include <vector>

namespace gisim {

// One design (who sends what where, when a frame ends, what each rank holds) and the traffic models
// (what the payloads are) it runs.
struct DesignFacts {
  std::string design;                 // as results call it: master_blocking, peer_to_peer, ...
  std::vector<std::string> traffic;   // the cycle.traffic values it runs: "physical", "sampled", "worst_case"
  std::string distribution;           // the cycle.distribution that selects it ...
  std::string variant;                // ... and the cycle.variant ("" where the distribution takes none)
  std::string results_name;           // its name in frames and tables ("" = design)
  std::string source;                 // its file, from sim/
  std::string sends;                  // who sends a photon where
  std::string frame_ends;             // when a frame ends, and what that costs
  std::string holds;                  // what a slave holds
  std::vector<std::string> own_keys;  // cycle keys only the designs naming them take (gather_map, replication)
  int tags = 0;                       // MPI tags it uses, numbered 0..tags-1 within its block
  // Of those, the tags whose messages carry photons or hits, so that their size follows the photon
  // count: what the sampled traffic model scales to the full frame (rank/traffic/photon_sample.hpp).
  // A design that runs "sampled" names at least one.
  std::vector<int> payload_tags;
};

// Whether `facts` runs `traffic`.
bool runs_traffic(const DesignFacts& facts, const std::string& traffic);

// Every implementation, in the CMake list's order.
const std::vector<DesignFacts>& design_catalogue();

// The design the cycle keys select; nullptr when there is none or it does not run that traffic model.
const DesignFacts* find_design(const std::string& distribution, const std::string& variant, const std::string& traffic);

// The choices of cycle.distribution and cycle.variant, each once, in the catalogue's order.
std::vector<const char*> distribution_choices();
std::vector<const char*> variant_choices();

// The designs (distribution + variant) that run `traffic`, in words ("master (blocking), peer_to_peer").
std::string designs_running(const std::string& traffic);
// The traffic models `distribution` (+ `variant`) runs, in words ("physical, sampled").
std::string traffic_models_of(const std::string& distribution, const std::string& variant);

// Whether some design's own_keys name `key`, and whether the selected one's do.
bool is_design_key(const std::string& key);
bool design_takes_key(const DesignFacts& facts, const std::string& key);

// The first MPI tag of `facts`' block. Blocks are handed out in the catalogue's order, above the
// tags of the modules the designs share (kSharedTags). Throws std::logic_error for facts that break
// the catalogue's rules (too many tags, a payload tag outside the block, "sampled" without one).
int first_tag(const DesignFacts& facts);
constexpr int kSharedTags = 10;  // 1..9: partition hand-out, leaf motion, moving spheres, rank reports
constexpr int kTagBlock = 10;    // tags a design may use at most

// The README's design table (a generated block, "designs").
std::string design_table();

}  // namespace gisim
