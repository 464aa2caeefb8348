#include "frontend/input/smpi_options.hpp"

#include "json_reader.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>

namespace gisim {

namespace {

// What one settable key accepts: a list of words, or a number in [lo, hi] (whole when `integer`).
struct SmpiKeySpec {
  const char* key;
  std::vector<const char*> words;
  double lo = 0, hi = 0;
  bool integer = false;
  const char* meaning;
  bool file_name = false;  // a plain file name, checked by check_trace_file_name
};

constexpr const char* kTraceFileKey = "tracing/filename";
constexpr const char* kPajeTraceSuffix = ".trace";

// Algorithm names as SimGrid 3.32 lists them ("Collective 'barrier' has no algorithm ...").
const std::vector<SmpiKeySpec>& settable_keys() {
  static const std::vector<SmpiKeySpec> keys = {
      {"smpi/barrier",
       {"default", "ompi", "ompi_basic_linear", "ompi_two_procs", "ompi_tree", "ompi_bruck", "ompi_recursivedoubling",
        "ompi_doublering", "mpich_smp", "mpich", "mvapich2_pair", "mvapich2", "impi", "automatic"},
       0,
       0,
       false,
       "barrier algorithm (two per frame)"},
      {"smpi/gather",
       {"default", "ompi", "ompi_basic_linear", "ompi_binomial", "ompi_linear_sync", "mpich", "mvapich2",
        "mvapich2_two_level", "impi", "automatic"},
       0,
       0,
       false,
       "gather algorithm (per-rank reports, communicator splits)"},
      {"smpi/bcast",
       {"default",
        "arrival_pattern_aware",
        "arrival_pattern_aware_wait",
        "arrival_scatter",
        "binomial_tree",
        "flattree",
        "flattree_pipeline",
        "NTSB",
        "NTSL",
        "NTSL_Isend",
        "scatter_LR_allgather",
        "scatter_rdb_allgather",
        "SMP_binary",
        "SMP_binomial",
        "SMP_linear",
        "ompi",
        "ompi_split_bintree",
        "ompi_pipeline",
        "mpich",
        "mvapich2",
        "mvapich2_inter_node",
        "mvapich2_intra_node",
        "mvapich2_knomial_intra_node",
        "impi",
        "automatic"},
       0,
       0,
       false,
       "broadcast algorithm"},
      {"smpi/allgather",
       {"default",
        "2dmesh",
        "3dmesh",
        "bruck",
        "GB",
        "loosely_lr",
        "NTSLR",
        "NTSLR_NB",
        "pair",
        "rdb",
        "rhv",
        "ring",
        "SMP_NTS",
        "smp_simple",
        "spreading_simple",
        "ompi",
        "ompi_neighborexchange",
        "mvapich2",
        "mvapich2_smp",
        "mpich",
        "impi",
        "automatic"},
       0,
       0,
       false,
       "allgather algorithm"},
      {"smpi/allreduce",
       {"default",
        "lr",
        "rab1",
        "rab2",
        "rab_rdb",
        "rdb",
        "smp_binomial",
        "smp_binomial_pipeline",
        "smp_rdb",
        "smp_rsag",
        "smp_rsag_lr",
        "smp_rsag_rab",
        "redbcast",
        "ompi",
        "ompi_ring_segmented",
        "mpich",
        "mvapich2",
        "mvapich2_rs",
        "mvapich2_two_level",
        "impi",
        "rab",
        "automatic"},
       0,
       0,
       false,
       "allreduce algorithm"},
      {"smpi/reduce",
       {"default",
        "arrival_pattern_aware",
        "binomial",
        "flat_tree",
        "NTSL",
        "scatter_gather",
        "ompi",
        "ompi_chain",
        "ompi_pipeline",
        "ompi_basic_linear",
        "ompi_in_order_binary",
        "ompi_binary",
        "ompi_binomial",
        "mpich",
        "mvapich2",
        "mvapich2_knomial",
        "mvapich2_two_level",
        "impi",
        "rab",
        "automatic"},
       0,
       0,
       false,
       "reduce algorithm"},
      {"smpi/scatter",
       {"default", "ompi", "ompi_basic_linear", "ompi_linear_nb", "ompi_binomial", "mpich", "mvapich2",
        "mvapich2_two_level_binomial", "mvapich2_two_level_direct", "impi", "automatic"},
       0,
       0,
       false,
       "scatter algorithm"},
      {"smpi/coll-selector",
       {"default", "ompi", "mpich", "mvapich2", "impi", "automatic"},
       0,
       0,
       false,
       "pick every collective's algorithm as this MPI library would"},
      {"smpi/send-is-detached-thresh",
       {},
       0,
       1e10,
       true,
       "bytes: sends up to this size are eager (the platform sets it)"},
      {"smpi/async-small-thresh",
       {},
       0,
       1e10,
       true,
       "bytes: messages up to this size flow before the receive is posted"},
      {"network/model", {"CM02", "SMPI", "LV08", "IB"}, 0, 0, false, "network model (gisim's platforms use CM02)"},
      {"network/crosstraffic", {"0", "1", "no", "yes"}, 0, 0, false, "TCP acknowledgement traffic on the reverse path"},
      {"contexts/factory", {"raw", "boost", "ucontext", "thread"}, 0, 0, false, "how ranks are switched"},
      {"contexts/nthreads", {}, 1, 256, true, "threads that run ranks in parallel (1: sequential)"},
      {"contexts/parallel-threshold", {}, 1, 1e9, true, "ranks ready at once before threads are used"},
      {"contexts/synchro", {"futex", "posix", "busy_wait"}, 0, 0, false, "how parallel context threads synchronise"},
      {"contexts/stack-size", {}, 16, 1048576, true, "KiB of stack per rank"},
      {"contexts/guard-size", {}, 0, 1024, true, "guard pages per rank stack"},
      {"smpi/display-timing", {"yes", "no"}, 0, 0, false, "print simulated and wall time at the end"},
      // SimGrid's own Paje trace of the run, written into the results folder.
      {"tracing", {"yes", "no"}, 0, 0, false, "write SimGrid's Paje trace of the run into the results folder"},
      {kTraceFileKey,
       {},
       0,
       0,
       false,
       "the Paje trace's file name in the results folder (default simgrid.trace)",
       true},
      {"tracing/smpi", {"yes", "no"}, 0, 0, false, "trace the MPI calls of every rank"},
      {"tracing/smpi/computing", {"yes", "no"}, 0, 0, false, "trace the compute between MPI calls as states"},
      {"tracing/smpi/sleeping", {"yes", "no"}, 0, 0, false, "trace sleeps (the tick model's waits) as states"},
      {"tracing/smpi/group", {"yes", "no"}, 0, 0, false, "group the ranks' containers by host"},
      {"tracing/smpi/internals", {"yes", "no"}, 0, 0, false, "trace the point-to-point calls inside collectives"},
      {"tracing/smpi/display-sizes", {"yes", "no"}, 0, 0, false, "put message sizes in the trace's links"},
      {"tracing/smpi/format", {"Paje"}, 0, 0, false, "the trace format (Paje only: one file, read by pj_dump)"},
      {"tracing/categorized", {"yes", "no"}, 0, 0, false, "trace categorized resource use"},
      {"tracing/uncategorized", {"yes", "no"}, 0, 0, false, "trace uncategorized resource use"},
      {"tracing/platform", {"yes", "no"}, 0, 0, false, "trace the platform's hosts and links"},
      {"tracing/platform/topology", {"yes", "no"}, 0, 0, false, "trace the platform's topology"},
      {"tracing/actor", {"yes", "no"}, 0, 0, false, "trace the actors' states"},
      {"tracing/basic", {"yes", "no"}, 0, 0, false, "write basic Paje (no extended event types)"},
      {"tracing/disable-destroy", {"yes", "no"}, 0, 0, false, "keep containers to the end of the trace"},
      {"tracing/precision", {}, 0, 20, true, "digits after the decimal point of the trace's time stamps"},
  };
  return keys;
}

// Keys gisim sets itself, and why a user may not.
const char* refused_reason(const std::string& key) {
  if (key == "smpi/simulate-computation" || key == "smpi/wtime")
    return "gisim charges modelled compute only (design principle 2: same scenario, same output)";
  if (key == "smpi/privatization") return "gisim runs -no-privatize (the cycle has no globals) to reach 16,384 ranks";
  if (key == "smpi/np" || key == "smpi/hostfile")
    return "gisim sizes the run and writes the hostfile from the platform";
  return nullptr;
}

std::string joined(const std::vector<const char*>& words) {
  std::string out;
  for (const char* w : words) out += std::string(out.empty() ? "" : ", ") + w;
  return out;
}

std::string allowed_of(const SmpiKeySpec& spec) {
  if (spec.file_name) return std::string("a plain file name ending in ") + kPajeTraceSuffix;
  if (!spec.words.empty()) return joined(spec.words);
  char range[96];
  std::snprintf(range, sizeof range, "%s in [%.15g, %.15g]", spec.integer ? "a whole number" : "a number", spec.lo,
                spec.hi);
  return range;
}

}  // namespace

std::string settable_smpi_keys() {
  std::string out;
  for (const auto& k : settable_keys())
    out += std::string("  ") + k.key + ": " + allowed_of(k) + " (" + k.meaning + ")\n";
  return out;
}

namespace {

// The trace is written into the results folder: a plain name there, which gisim's own result
// files (none ends in .trace) cannot share.
void check_trace_file_name(const SmpiOption& o, const std::string& named) {
  const std::string& name = o.value;
  const bool plain = !name.empty() && name.front() != '.' && std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-';
  });
  const std::size_t suffix = std::char_traits<char>::length(kPajeTraceSuffix);
  if (!plain || name.size() <= suffix || name.compare(name.size() - suffix, suffix, kPajeTraceSuffix) != 0)
    throw InputError(named + ": \"" + name + "\" is not allowed for " + o.key +
                     "; allowed: a plain file name (letters, digits, '.', '_', '-'; no folder) ending in " +
                     kPajeTraceSuffix + ", written into the results folder");
}

}  // namespace

std::string paje_trace_file(const SmpiOptions& options) {
  std::string tracing = "no", file = "simgrid.trace";
  for (const auto& o : options) {
    if (o.key == "tracing") tracing = o.value;
    if (o.key == kTraceFileKey) file = o.value;
  }
  return tracing == "yes" ? file : "";
}

SmpiOptions with_paje_trace_file(const SmpiOptions& options) {
  const std::string file = paje_trace_file(options);
  return file.empty() ? options : merge_smpi_options(options, {{kTraceFileKey, file}});
}

void check_smpi_option(const SmpiOption& o, const std::string& where) {
  const std::string named = where + " " + o.key + ":" + o.value;
  if (const char* reason = refused_reason(o.key))
    throw InputError(named + ": gisim sets " + o.key + " itself: " + reason);
  const auto& keys = settable_keys();
  const auto spec = std::find_if(keys.begin(), keys.end(), [&](const SmpiKeySpec& k) { return o.key == k.key; });
  if (spec == keys.end()) {
    std::string names;
    for (const auto& k : keys) names += std::string(names.empty() ? "" : ", ") + k.key;
    throw InputError(named + ": unknown or unsupported smpirun option \"" + o.key + "\"; allowed keys: " + names);
  }
  if (spec->file_name) {
    check_trace_file_name(o, named);
    return;
  }
  if (!spec->words.empty()) {
    if (std::none_of(spec->words.begin(), spec->words.end(), [&](const char* w) { return o.value == w; }))
      throw InputError(named + ": \"" + o.value + "\" is not allowed for " + o.key + "; allowed: " + allowed_of(*spec));
    return;
  }
  char* end = nullptr;
  const double v = std::strtod(o.value.c_str(), &end);
  const bool whole = v == double(static_cast<long long>(v));
  if (o.value.empty() || *end != '\0' || v < spec->lo || v > spec->hi || (spec->integer && !whole))
    throw InputError(named + ": \"" + o.value + "\" is out of range for " + o.key + "; allowed " + allowed_of(*spec));
}

SmpiOption parse_smpi_cfg(const std::string& text, const std::string& where) {
  const auto colon = text.find(':');
  if (colon == std::string::npos || colon == 0)
    throw InputError(where + " \"" + text + "\": expected KEY:VALUE, e.g. smpi/barrier:ompi_tree");
  SmpiOption o{text.substr(0, colon), text.substr(colon + 1)};
  check_smpi_option(o, where);
  return o;
}

SmpiOptions scale_smpi_defaults(const PlatformModel& platform) {
  if (platform.homogeneous_slaves == 0) return {};
  // SimGrid 3.32's default barrier is ompi_basic_linear: every rank reports to rank 0 in turn.
  // The tree barrier measured fastest at 4,097 ranks (tools/bench_scale.sh; platforms/README.md).
  return {{"smpi/barrier", "ompi_tree"}};
}

SmpiOptions merge_smpi_options(SmpiOptions base, const SmpiOptions& overrides) {
  for (const auto& o : overrides) {
    const auto same = std::find_if(base.begin(), base.end(), [&](const SmpiOption& b) { return b.key == o.key; });
    if (same != base.end()) {
      same->value = o.value;
    } else {
      base.push_back(o);
    }
  }
  return base;
}

}  // namespace gisim
