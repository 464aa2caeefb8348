#include "frontend/input/scenario_keys.hpp"

#include "common/design_catalogue.hpp"
#include "common/run_plan.hpp"
#include "frontend/input/accuracy_spec.hpp"

#include <stdexcept>

namespace gisim {

namespace {

// One row of the table, written as a sentence: K("cycle.frames", KeyType::Integer).range(1, 100000)
// .by_default("10").doc("frames per cell").
struct K {
  ScenarioKey key;
  K(const char* path, KeyType type) {
    key.path = path;
    key.type = type;
  }
  K& range(double lo, double hi) {
    key.lo = lo;
    key.hi = hi;
    return *this;
  }
  K& one_of(std::vector<const char*> choices) {
    key.choices = std::move(choices);
    return *this;
  }
  K& by_default(const char* json) {
    key.fallback = json;
    return *this;
  }
  K& optional(const char* when_absent) {
    key.absent = when_absent;
    return *this;
  }
  K& only(const char* condition) {
    key.condition = condition;
    return *this;
  }
  ScenarioKey doc(const char* meaning) {
    key.meaning = meaning;
    return key;
  }
};

constexpr double kUint32Max = 4294967295.0;
constexpr double kMaxSlaves = 1 << 20;
constexpr double kMaxPhotons = 2147483648.0;  // 2^31
constexpr double kCoordinate = 1e30;          // scene units, as the scene loader allows

std::vector<ScenarioKey> make_table() {
  using T = KeyType;
  return {
      K("name", T::String)
          .only("`[a-z0-9_-]+`, 1 to 64 characters")
          .doc("identifier; results go to `results/runs/<name>/`"),
      K("description", T::String).by_default("\"\"").doc("free text"),
      K("platform", T::Path).only("a platform model (`platforms/README.md`)").doc("where the cycle runs"),
      K("cycle.traffic", T::Choice)
          .one_of({"worst_case", "physical", "sampled"})
          .by_default("\"worst_case\"")
          .doc("worst case: the paper's section 5.1 traffic, every photon returns as one hit plus, below the bounce "
               "limit, one bounced photon; physical: real photons emitted, binned and bounced on `scene`; sampled: the "
               "design's own frame on `cycle.sample_fraction` of them, bounced for real, with its photon and hit "
               "messages sent at the full count's size and the modelled compute of the full count "
               "(`sim/rank/traffic/photon_sample.hpp`; the physical keys apply, except `accuracy` and `outputs` "
               "(its map holds the sample only), `memory_limit_per_rank_MiB`, `replication.reply_deadline_s` and "
               "scenes with moving spheres). Which scenes need which: README, \"Traffic models: which scenes need "
               "which\""),
      K("cycle.sample_fraction", T::Number)
          .range(kMinSampleFraction, 1)
          .by_default("0.1")
          .only("sampled only")
          .doc("the share of each frame's photons bounced for real (at least one photon); at 1 the frame times are "
               "the physical cycle's exactly"),
      K("cycle.variant", T::Choice)
          .one_of(variant_choices())
          .by_default("\"blocking\"")
          .only("`\"async\"` physical only; `master` distribution only")
          .doc(
              "blocking point-to-point as the paper implemented (section 4.2), or non-blocking as it designed (3.2.2)"),
      K("cycle.distribution", T::Choice)
          .one_of(distribution_choices())
          .by_default("\"master\"")
          .only("physical only for all but `\"master\"`")
          .doc("the frame-cycle design (`sim/rank/designs/`, README \"Designs beyond the paper's master\"): `master` "
               "the "
               "paper's (with `cycle.variant`); `peer_to_peer` slaves hand leaving photons straight to the next leaf's "
               "slave, hits stay where they fall (gathered only for a photon map), termination by one allreduce per "
               "round; `image_space` every slave holds the whole scene and traces N/S photons of its own, maps merged "
               "at the master (refused when `memory_limit_per_rank_MiB` is smaller than the scene); `replicated` as "
               "`peer_to_peer`, but each partition (a run of k-d leaves) is held by `cycle.replication.replicas` "
               "slaves, "
               "photons spread over a partition's replicas by their measured speed, boundaries re-chosen from measured "
               "per-leaf cost, a straggler or a stopped slave survived (`sim/rank/designs/replicated.cpp`); "
               "`hierarchical` a tree of sub-masters: the master serves `cycle.hierarchy.groups` group masters, each "
               "the first slave of a run of neighbouring k-d leaves, which serve their own slaves; photons crossing "
               "groups go up to the master (`sim/rank/designs/hierarchical.cpp`)"),
      K("cycle.device.master", T::Choice)
          .one_of({"cpu", "cuda", "auto"})
          .by_default("\"auto\"")
          .only("physical only")
          .doc("where the master's kernels run inside its rank (`kernels/dispatch.hpp`): the CPU twins, the CUDA "
               "kernels (refused where CUDA is not usable), or CUDA when usable else the twins. Same photon map and "
               "same simulated times either way (compute is modelled); only wall time differs"),
      K("cycle.device.slave", T::Choice)
          .one_of({"cpu", "cuda", "auto"})
          .by_default("\"auto\"")
          .only("physical only")
          .doc("where each slave's kernels run, as `cycle.device.master`"),
      K("cycle.gather_map", T::Boolean)
          .by_default("false")
          .only("physical `peer_to_peer`, `replicated` only")
          .doc("gather the distributed photon map at the master every frame (its bytes and time count in the frame); "
               "the other designs always bring every hit to the master"),
      K("cycle.peer_counts", T::Choice)
          .one_of({"alltoall", "routed"})
          .by_default("\"alltoall\"")
          .only("physical or sampled `peer_to_peer` only")
          .doc("how each round tells every rank whether any photon is in flight and the bytes it will receive: "
               "an 8-byte `MPI_Allreduce` and an `MPI_Alltoall` of counts (N+1 entries a rank, (N+1)^2 pairs a "
               "round), or routed: one exchange of ceil(log2(N+1)) steps, one message or two each to a fixed "
               "partner, that carries only the counts there are to their receivers (Bruck's all-to-all) and "
               "whether any rank is sending (a dissemination), so a rank holds and sends only the counts it meets. "
               "Same photons, hits and map either way; only the round's messages, and so the times, differ"),
      K("cycle.hierarchy.groups", T::Integer)
          .range(1, kMaxSlaves)
          .optional("round(sqrt(slaves)) in each cell")
          .only("`hierarchical` only; at most the fewest `sweep.machines`")
          .doc("groups of slaves, each a run of neighbouring slaves in the k-d tree's depth-first leaf order (as even "
               "as they go, the longer first) whose first slave is also its group master: it bins for and serves the "
               "others, the master serves the group masters. 1: one group master between the master and every slave"),
      K("cycle.replication.replicas", T::Integer)
          .range(1, 64)
          .by_default("2")
          .only("`replicated` only; a divisor of every `sweep.machines` entry")
          .doc("slaves holding each partition: slaves / replicas partitions; slave s belongs to partition (s-1) mod "
               "partitions"),
      K("cycle.replication.leaves_per_partition", T::Integer)
          .range(1, 64)
          .by_default("4")
          .only("`replicated` only")
          .doc("k-d leaves per partition: the grain the load balancing moves between partitions"),
      K("cycle.replication.rebalance_every", T::Integer)
          .range(0, 100000)
          .by_default("2")
          .only("`replicated` only")
          .doc("every this many frames the partition boundaries are re-chosen from the last frame's measured per-leaf "
               "cost (BVH nodes visited) against each partition's live replicas' measured speed; leaves that change "
               "hands are re-sent by the master, their bytes charged in that frame (`partition_bytes_moved` in "
               "frames.jsonl); 0: never"),
      K("cycle.replication.straggler.slave", T::Integer)
          .range(1, kMaxSlaves)
          .optional("no straggler")
          .only("`replicated` only; at most the fewest `sweep.machines`")
          .doc("a slave whose modelled compute takes `slowdown` times as long from `from_frame` on (simulated clock "
               "only); its replicas get more photons from the next frame on"),
      K("cycle.replication.straggler.from_frame", T::Integer)
          .range(0, 99999)
          .by_default("0")
          .only("below `cycle.frames`")
          .doc("the first frame the straggler is slow in"),
      K("cycle.replication.straggler.slowdown", T::Number)
          .range(1, 1e6)
          .only("with `straggler.slave`")
          .doc("how many times longer the straggler's modelled compute takes"),
      K("cycle.replication.stop.slave", T::Integer)
          .range(1, kMaxSlaves)
          .optional("no slave stops")
          .only("`replicated` only, with `replicas` >= 2; at most the fewest `sweep.machines`")
          .doc("a slave that stops at `at_frame`: it takes its first photons and never answers; every sender re-sends "
               "them to its replicas (`photons_resent` in frames.jsonl), no photon lost. Detection is modelled as free "
               "(its flag arrives with the next round's allreduce)"),
      K("cycle.replication.stop.at_frame", T::Integer)
          .range(0, 99999)
          .only("with `stop.slave`; below `cycle.frames`")
          .doc("the frame the slave stops in"),
      K("cycle.replication.reply_deadline_s", T::Number)
          .range(0.01, 86400)
          .optional("no deadline: rounds by MPI collectives")
          .only("`replicated` only, with `replicas` >= 2, on `--backend mpich`; not with moving spheres")
          .doc("wall seconds the master waits for any reply of a slave (longer than a slave's longest round and "
               "than handing out the scene); one that does not answer in time, nor within as long again when asked, "
               "is dropped for the rest of the cell and its "
               "replicas run the frame again (`attempts_abandoned`, `slaves_dropped` in frames.jsonl): a real stopped "
               "or slow slave, where `stop` models one. On the SMPI back end the key is read and not used"),
      K("cycle.bounce_limit", T::Integer).range(1, 64).doc("bounce depth D; D+1 rounds per frame"),
      K("cycle.frames", T::Integer).range(1, 100000).by_default("10").doc("frames per cell (the paper ran 10)"),
      K("cycle.photon_bytes", T::Integer)
          .range(1, 4096)
          .by_default("36")
          .only("worst case only")
          .doc("one photon on the wire: origin, direction, power as 3 float32 each"),
      K("cycle.hit_bytes", T::Integer)
          .range(1, 4096)
          .by_default("36")
          .only("worst case only")
          .doc("one photon-map hit: position, incoming direction, power as 3 float32 each"),
      K("cycle.wire_format", T::Choice)
          .one_of({"float", "compact"})
          .by_default("\"float\"")
          .only("physical only")
          .doc("photons 48 / 24 bytes, hits 44 / 20 bytes (`core/wire_format.hpp`); only float keeps \"partitioned "
               "equals whole\" bit for bit. Compact keeps positions as float32 but decodes a photon's direction up "
               "to 1.58 degrees off (a hit's incoming direction 0.79 degrees), so a photon lands up to 2.76 cm per "
               "metre of flight from its float path; validate warns for a spot light of half-angle below 1.58 degrees"),
      K("cycle.seed", T::Integer)
          .range(0, kUint32Max)
          .by_default("1")
          .only("physical only")
          .doc("keys every photon's random numbers with (frame, photon id, bounce)"),
      K("scene", T::Path)
          .only("a scene file (`scenes/README.md`), physical only; it must split into one k-d leaf per slave at the "
                "largest `sweep.machines`")
          .doc("loaded by the master, partitioned into one k-d leaf per slave"),
      K("devices.master", T::Path)
          .only("a device model (`platforms/README.md`), physical only")
          .doc("turns the master's counted work (emission, binning) into seconds"),
      K("devices.slave", T::Path)
          .only("a device model (`platforms/README.md`), physical only")
          .doc("turns a slave's counted work (LBVH build, bounce) into seconds"),
      K("memory_limit_per_rank_MiB", T::Number)
          .range(1, 1e9)
          .optional("none")
          .only("physical only")
          .doc("validate refuses, with the figure, a sweep whose slave would hold more: its share of the scene on "
               "each `sweep.machines` (the same partition the run makes), their BVH and the buffers of the most "
               "photons; image_space: the whole scene; hierarchical: a group master also the k-d tree and its "
               "group's bins and replies for a frame's photons"),
      K("sweep.machines", T::Series)
          .range(1, kMaxSlaves)
          .only("at most the platform's slaves; at most 1024 entries, each once")
          .doc("slave counts"),
      K("sweep.photons", T::Series)
          .range(1, kMaxPhotons)
          .only("at most 1024 entries, each once, 4096 cells in all")
          .doc("photons emitted per frame; validate refuses a sweep whose photon and hit buffers alone exceed "
               "`memory_limit_per_rank_MiB` or this machine's memory, with the figure"),
      K("compare.table5_fps", T::Path)
          .optional("none")
          .only("CSV in the paper's layout, positive values, on the sweep's grid")
          .doc("compare FPS with this table (read by validate)"),
      K("compare.table6_ms", T::Path)
          .optional("none")
          .only("CSV in the paper's layout, positive values, on the sweep's grid")
          .doc("compare mean ms per frame with this table (read by validate)"),
      K("accuracy.reference", T::Choice)
          .one_of({"point_light_plane", "area_light", "sphere_furnace", "mirror_ceiling", "glass_slab", "none"})
          .only("physical only; with `accuracy`; or an object, `accuracy.reference.photons` or `.seeds`")
          .doc("what each cell's last photon map is measured against: a closed form (`core/analytic_irradiance.hpp`; "
               "the scene must match it, e.g. one point light); for scenes without one, a reference map or the "
               "spread across seeds (the next two keys, `sim/frontend/analysis/accuracy_reference.hpp`); without "
               "`accuracy`, no "
               "accuracy is measured"),
      K("accuracy.reference.photons", T::Integer)
          .range(kMinReferencePhotons, kMaxPhotons)
          .optional("no reference map")
          .only("`accuracy.reference` an object holding this key or `seeds`, not both")
          .doc("a reference map of N photons traced once per run with another seed (same density rule; kept as "
               "`reference/map_N_seedS.hits` in the results folder, with its estimates at the points in "
               "`map_N_seedS.values.csv`, and reused by the next run into that folder)"),
      K("accuracy.reference.seeds", T::Integer)
          .range(2, 64)
          .optional("no seed spread")
          .only("`accuracy.reference` an object holding this key or `photons`, not both")
          .doc("the spread across S maps of the cell's photon count: rms_rel_error is then the RMS relative "
               "standard deviation; bias is left empty"),
      K("accuracy.points", T::Object)
          .only("`{\"corner\", \"edge_u\", \"edge_v\": [x,y,z], \"count\": [nu, nv] each [1, 1000], \"normal\": "
                "[x,y,z]}` or `{\"on_sphere\": n}` (n in [1, 100000], on the scene's sphere, normals inwards); with "
                "`accuracy`")
          .doc("where irradiance is estimated and compared"),
      K("accuracy.density.rule", T::Choice)
          .one_of({"fixed_k", "growing_k", "fixed_radius", "shrinking_radius"})
          .by_default("\"fixed_k\"")
          .doc("the density estimate (`core/density_rule.hpp`)"),
      K("accuracy.density.k", T::Integer)
          .range(3, 1000000)
          .by_default("50")
          .only("k < 3: infinite variance, refused; the k rules only")
          .doc("fixed_k: k; growing_k: k at `reference_photons`"),
      K("accuracy.density.reference_photons", T::Number)
          .range(1, 1e12)
          .by_default("1000")
          .only("growing_k and shrinking_radius only")
          .doc("the photon count at which `k` or `radius` holds"),
      K("accuracy.density.exponent", T::Number)
          .range(1e-3, 1)
          .by_default("1")
          .only("growing_k only")
          .doc("growing_k: k = max(3, round(k (N / reference_photons)^exponent))"),
      K("accuracy.density.radius", T::Number)
          .range(1e-30, kCoordinate)
          .only("scene units; the radius rules only, required there")
          .doc("fixed_radius: the gather radius; shrinking_radius: r0 at `reference_photons`"),
      K("accuracy.density.alpha", T::Number)
          .range(1e-3, 0.999)
          .by_default("0.6666666666666666")
          .only("shrinking_radius only")
          .doc("shrinking_radius: r = r0 (N / reference_photons)^(-(1 - alpha)/2), progressive photon mapping's "
               "schedule (default 2/3)"),
      K("accuracy.density.boundary_correction", T::Boolean)
          .by_default("false")
          .doc("divide by the gather disc's area on the surface, not π r² (open edges and corners)"),
      K("outputs.photon_maps", T::Boolean)
          .by_default("false")
          .only("physical only")
          .doc("write each cell's last map as `photon_maps/cellN.hits` (`docs/photon_map_format.md`)"),
      K("outputs.irradiance_points", T::String)
          .optional("none")
          .only("a CSV file `x,y,z,nx,ny,nz`, relative to the scenario file; physical only")
          .doc("write `irradiance/cellN.csv` at these points (same rule as `accuracy.density`)"),
      K("outputs.render", T::Boolean)
          .by_default("false")
          .only("physical only")
          .doc("write `render/cellN.png` from the scene's camera"),
      K("outputs.render_view", T::Choice)
          .one_of({"radiance", "irradiance"})
          .by_default("\"radiance\"")
          .only("physical only")
          .doc("irradiance: E/π as if every diffuse albedo were 1 (shows maps on black surfaces)"),
      K("output", T::String)
          .optional("`results/runs/<name>` under the current folder")
          .only("a folder gisim may write (`sim/frontend/input/result_folder.hpp`), relative to the scenario file")
          .doc("results folder"),
      K("smpi", T::Object)
          .optional("none")
          .only("`\"KEY\": \"VALUE\"` pairs: the keys and values `gisim run --help` lists (SimGrid 3.32's collective "
                "algorithms, `contexts/*`, `network/model`, SimGrid's Paje trace `tracing`, `tracing/smpi/*`, ...: the "
                "trace goes into the results folder, `tracing/filename` a plain name ending in `.trace`); "
                "`smpi/simulate-computation`, `smpi/wtime`, "
                "`smpi/privatization`, `smpi/np` and `smpi/hostfile` are gisim's own and refused")
          .doc("smpirun `--cfg` options over the platform's and gisim's defaults; `--smpi-cfg KEY:VALUE` overrides "
               "them"),
  };
}

// The table's row for `path`, read from `object`: a loader that reads a key from the wrong object or
// as another type than the table gives is a bug, caught here.
const ScenarioKey& row_for(const JsonObjectReader& object, const std::string& path, KeyType type) {
  const ScenarioKey& k = scenario_key(path);
  if (k.type != type)
    throw std::logic_error("scenario key " + path + " is read with another type than its table gives");
  if (object.path_of(k.name()) != path)
    throw std::logic_error("scenario key " + path + " is read from " + object.path_of(k.name()));
  return k;
}

}  // namespace

std::string ScenarioKey::name() const {
  const std::string p = path;
  return p.substr(p.find_last_of('.') + 1);
}

const std::vector<ScenarioKey>& scenario_keys() {
  static const std::vector<ScenarioKey> table = make_table();  // immutable once built
  return table;
}

const ScenarioKey& scenario_key(const std::string& path) {
  for (const ScenarioKey& k : scenario_keys())
    if (path == k.path) return k;
  throw std::logic_error("scenario key " + path + " is not in the table (sim/frontend/input/scenario_keys.cpp)");
}

std::int64_t read_integer_key(const JsonObjectReader& object, const std::string& path) {
  const ScenarioKey& k = row_for(object, path, KeyType::Integer);
  const auto lo = std::int64_t(k.lo), hi = std::int64_t(k.hi);
  return k.fallback ? object.integer_or(k.name(), nlohmann::json::parse(k.fallback).get<std::int64_t>(), lo, hi)
                    : object.integer(k.name(), lo, hi);
}

double read_number_key(const JsonObjectReader& object, const std::string& path) {
  const ScenarioKey& k = row_for(object, path, KeyType::Number);
  return k.fallback ? object.number_or(k.name(), nlohmann::json::parse(k.fallback).get<double>(), k.lo, k.hi)
                    : object.number(k.name(), k.lo, k.hi);
}

bool read_boolean_key(const JsonObjectReader& object, const std::string& path) {
  const ScenarioKey& k = row_for(object, path, KeyType::Boolean);
  const bool fallback = k.fallback && nlohmann::json::parse(k.fallback).get<bool>();
  if (!k.fallback && !object.has(k.name())) object.fail(k.name(), "required key is missing");
  return object.boolean_or(k.name(), fallback);
}

std::string read_string_key(const JsonObjectReader& object, const std::string& path) {
  const ScenarioKey& k = row_for(object, path, KeyType::String);
  return k.fallback ? object.string_or(k.name(), nlohmann::json::parse(k.fallback).get<std::string>())
                    : object.string(k.name());
}

std::string read_choice_key(const JsonObjectReader& object, const std::string& path) {
  const ScenarioKey& k = row_for(object, path, KeyType::Choice);
  if (k.fallback && !object.has(k.name())) return nlohmann::json::parse(k.fallback).get<std::string>();
  return object.choice(k.name(), k.choices);
}

std::string read_path_key(const JsonObjectReader& object, const std::string& path) {
  return object.input_file(row_for(object, path, KeyType::Path).name());
}

}  // namespace gisim
