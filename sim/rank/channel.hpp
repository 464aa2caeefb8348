#pragma once
// Point-to-point messages between master and slaves, blocking or non-blocking, with the traffic
// counted, the time spent in MPI measured on the MPI clock (simulated under SMPI), and the modelled
// per-message software overhead charged on the calling rank. The rank's modelled compute is
// gathered in pending_compute() and run before each MPI call (compute_charge.hpp).
// Only MPI calls that both SMPI 3.32 and MPICH 4.0 support (design principle 9); no probing or
// polling, which SMPI charges with growing simulated time: receives go into upper-bound buffers
// and their sizes are read back with MPI_Get_count.
#include "rank/compute_charge.hpp"
#include "rank/link_shaping.hpp"
#include "rank/receive_buffer.hpp"
#include "rank/train_pacing.hpp"

#include <mpi.h>

#include <cstddef>
#include <cstdint>
#include <map>
#include <unordered_map>
#include <vector>

namespace gisim {

struct TrafficCounters {
  std::uint64_t messages_sent = 0;
  std::uint64_t messages_received = 0;
  std::uint64_t bytes_sent = 0;
  std::uint64_t bytes_received = 0;
  double send_s = 0;     // MPI clock seconds inside sends and waits for sends
  double receive_s = 0;  // MPI clock seconds inside receives and waits for receives
  // Sent + received, per peer this rank exchanged with: only the peers it met, so a slave that
  // talks to its master holds one entry, not one per rank (no N^2 state at thousands of ranks).
  std::unordered_map<int, std::uint64_t> bytes_with_peer;
};

struct ReceivedMessage {
  std::size_t bytes = 0;
  int tag = 0;
  int source = 0;
};

class Channel {
 public:
  // measure_time: keep send_s / receive_s, read on the rank's clock around each call (the worst-case
  // sweep, which reports no breakdown, leaves it off).
  Channel(MPI_Comm comm, double message_overhead_s, bool measure_time = false);
  // Its pending compute points at its tick schedule: not copied or moved.
  Channel(const Channel&) = delete;
  Channel& operator=(const Channel&) = delete;
  ~Channel() { shaping_.release(); }  // a channel ends with its cell, before MPI_Finalize
  // > 0: every wait busy-polls, MPI_Test then this much CPU charged on the host, as MPICH's
  // blocking calls spin on an oversubscribed host (sim/rank/host_sharing.hpp says when). 0: blocking waits.
  void set_poll_slice(double seconds) { poll_slice_s_ = seconds; }
  // The tick model instead (host_sharing.hpp), for this rank's waits and, through pending_compute(),
  // its compute.
  // Measured trains of messages (common/train_gaps.hpp): under SMPI a send that follows this
  // rank's previous one on a busy link leaves one measured gap after it (rank/train_pacing.hpp).
  void set_train_gaps(TrainGaps gaps) { pacing_.set_gaps(std::move(gaps)); }
  // A token-bucket shaper on every link (common/token_bucket.hpp): under SMPI a message is held back
  // while its sender's or receiver's bucket lacks its bytes, its receiver waiting for it
  // (rank/link_shaping.hpp).
  void set_token_bucket(const TokenBucket& bucket) { shaping_.set_bucket(bucket, comm_); }
  void set_tick_schedule(const TickSchedule& ticks) {
    ticks_ = ticks;
    pending_.follow(&ticks_);
  }

  // The sampled traffic model (rank/traffic/photon_sample.hpp): a message with one of `tags` carries
  // photons or hits of a sample, each standing for `weight` of the frame's. It goes out at the size
  // the full count would give (wire_bytes), its real bytes first behind an 8-byte length and the rest
  // padding; its receiver gets the real bytes back, and the counters count what went over the wire.
  // Other messages (geometry, control) are sent as they are. Weight 1: every message as it is.
  void scale_payloads(double weight, std::vector<int> tags);
  std::size_t wire_bytes(std::size_t payload_bytes) const;

  void send(const void* data, std::size_t bytes, int destination, int tag);
  // Receives into a buffer of `capacity` bytes.
  ReceivedMessage receive(void* data, std::size_t capacity, int source, int tag);

  // Non-blocking forms for the asynchronous cycle. A posted receive is counted when it completes.
  MPI_Request post_send(const void* data, std::size_t bytes, int destination, int tag);
  MPI_Request post_receive(void* data, std::size_t capacity, int source, int tag);
  void wait_sends(std::vector<MPI_Request>& requests);
  // Waits for any of `requests` (receives) to complete; returns it and its index.
  ReceivedMessage wait_any_receive(std::vector<MPI_Request>& requests, int* index);

  void barrier();

  // Collectives over the whole communicator (peer_to_peer's termination, counts and gathers). Their
  // MPI time counts as receive time (waiting for the others); one message overhead is charged per
  // call; their bytes are not counted per peer.
  std::uint64_t all_reduce_sum(std::uint64_t mine);
  void all_reduce_sum(std::vector<std::uint64_t>& values);  // element by element, in place
  void all_to_all(const std::vector<std::uint64_t>& send, std::vector<std::uint64_t>& receive);
  // Raw gather: rank 0 gets every rank's `bytes` bytes in rank order into `all`.
  void gather_bytes(const void* mine, std::size_t bytes, void* all);

  // For messages sent or received past the channel's own calls (rank/straggler_group.hpp): counted
  // as the channel counts its own.
  void note_sent(std::size_t bytes, int destination, int tag);
  ReceivedMessage note_received(const MPI_Status& status);
  // A receive wait from `start` to `end` on the MPI clock.
  void note_receive_wait(double start, double end);
  bool measures_time() const { return measure_time_; }

  PendingCompute& pending_compute() { return pending_; }
  // Send and receive spans, messages and the pending compute's spans go to `trace` from now on
  // (none: nullptr); it needs the breakdown measured (measure_time).
  void set_trace(RankTrace* trace);
  RankTrace* trace() const { return trace_; }
  const TrafficCounters& counters() const { return counters_; }
  std::uint64_t bytes_with(int peer) const;  // sent + received with `peer` since the reset
  void reset_counters();
  MPI_Comm comm() const { return comm_; }

 private:
  void count_received(const MPI_Status& status, ReceivedMessage* out);
  // Time in a send or a receive that began at `start` and ends now, counted (and traced).
  void count_send_time(double start);
  void count_receive_time(double start) { note_receive_wait(start, now()); }
  // Sampled payloads (scale_payloads): whether a receive for `tag` may get one, the message to send
  // for `bytes` of `data` (its wire form, in `wire`, or `data` itself), and the real bytes of a
  // received message copied from its wire form into the caller's buffer.
  bool may_carry_payload(int tag) const;
  bool carries_payload(int tag) const;
  const void* to_wire(const void* data, std::size_t& bytes, int tag, std::vector<std::uint8_t>& wire) const;
  std::size_t from_wire(const std::uint8_t* wire, std::size_t wire_count, int tag, void* data,
                        std::size_t capacity) const;
  // The MPI clock when the breakdown is measured, with the compute before it charged.
  double now() {
    if (!measure_time_) return 0.0;
    pending_.flush();
    return rank_clock_s();
  }
  // The per-message overhead, charged with the compute around it.
  void charge_overhead() { pending_.add(message_overhead_s_); }
  // Under oversubscription (busy_polls()) a blocking wait is MPI_Test, then one poll slice of CPU
  // charged or a pause until the rank can test again (tick model), repeated until done, as MPICH's
  // busy-polling waits are; else the plain MPI wait.
  bool busy_polls() const { return poll_slice_s_ > 0 || ticks_.active(); }
  void after_failed_test();
  void wait(MPI_Request* request, MPI_Status* status);
  void wait_any(std::vector<MPI_Request>& requests, int* index, MPI_Status* status);

  MPI_Comm comm_;
  double message_overhead_s_;
  double poll_slice_s_ = 0.0;
  TickSchedule ticks_;
  TrainPacing pacing_;
  LinkShaping shaping_;
  bool measure_time_;
  TrafficCounters counters_;
  PendingCompute pending_;
  RankTrace* trace_ = nullptr;
  double payload_weight_ = 1.0;
  std::vector<int> payload_tags_;
  std::vector<std::uint8_t> send_wire_;  // a blocking send's wire form
  ReceiveBuffer receive_wire_;           // a blocking receive's
  struct PostedReceive {
    void* data;
    std::size_t capacity;
    ReceiveBuffer wire;
  };
  std::map<MPI_Request, PostedReceive> posted_receives_;           // receives posted into a wire buffer
  std::map<MPI_Request, std::vector<std::uint8_t>> posted_sends_;  // sends posted from one
};

}  // namespace gisim
