#pragma once
// The ranks of a cell that still answer, on the wall clock (the MPICH back end): what lets the
// replicated design go on past a stopped or slow slave, the fault an MPI program can survive (a
// killed rank ends an MPICH job; a stopped one only stops answering).
//
// Every call goes through the master with a deadline on each reply, never through an MPI collective
// (one stopped rank would hold every other rank in it): a slave sends the master its part and waits
// for the master's answer; the master waits at most `deadline_s` of wall clock for each part and
// for each point-to-point message it waits on. When one does not come in time, the master tells
// every slave still taking part to abandon the attempt; each answers (abandoning its own waits);
// a slave that does not answer within the deadline either is dropped for the rest of the cell. If
// every slave answered, no one is dropped and the deadline doubles (a round longer than it, not a
// fault). Every message's tag carries the attempt (its epoch), so what a dropped rank or an
// abandoned attempt sent late never matches a later receive: late answers are discarded. Inside a
// frame (InFrame) an abandoned call throws FrameAbandoned on every rank taking part, so the design
// runs the frame again over the ranks left; outside, the call is made again.
//
// A dropped slave, once it runs again, learns it was dropped at its next call and sits out the
// cell. At the cell's end (finish) every rank settles what it left in flight: the ranks taking part
// receive and discard what is addressed to them until the master says all are settled. Messages to
// a dropped rank that never runs again stay unsettled; MPI_Finalize may then hang, which the front
// end's grace for a hang in MPI_Finalize ends once every record is written.
#include "rank/rank_group.hpp"

#include <list>
#include <vector>

namespace gisim {

class StragglerGroup final : public RankGroup {
 public:
  // Collective over the channel's communicator, with every rank there (it duplicates it).
  // `largest_answer_bytes`: the largest payload any call's answer carries (an all-reduce's vector,
  // an all-to-all's column).
  StragglerGroup(Channel& channel, double deadline_s, std::size_t largest_answer_bytes);
  ~StragglerGroup() override;
  StragglerGroup(const StragglerGroup&) = delete;
  StragglerGroup& operator=(const StragglerGroup&) = delete;

  // While one lives, an abandoned call throws FrameAbandoned on every rank taking part.
  class InFrame {
   public:
    explicit InFrame(StragglerGroup& g) : group_(g) { group_.in_frame_ = true; }
    ~InFrame() { group_.in_frame_ = false; }
    InFrame(const InFrame&) = delete;
    InFrame& operator=(const InFrame&) = delete;

   private:
    StragglerGroup& group_;
  };

  bool takes_part(int rank) const override { return live_[std::size_t(rank)] != 0; }
  int tag(int design_tag) const override;
  // Master: slaves dropped since the last call (then reset), for the frame's record.
  std::uint64_t take_dropped_count() {
    const std::uint64_t n = dropped_since_;
    dropped_since_ = 0;
    return n;
  }
  // Master: calls of the frame cycle between frames (its barrier, its gather of the per-rank
  // reports) abandoned and run again since the last call (then reset), for the next frame's record.
  std::uint64_t take_abandoned_between_frames() {
    const std::uint64_t n = abandoned_between_frames_;
    abandoned_between_frames_ = 0;
    return n;
  }

  using RankGroup::all_reduce_sum;
  void send(const void* data, std::size_t bytes, int destination, int tag) override;
  ReceivedMessage receive(void* data, std::size_t capacity, int source, int tag) override;
  // The bytes are copied: an abandoned send may still be read by MPI after the caller reuses its buffer.
  MPI_Request post_send(const void* data, std::size_t bytes, int destination, int tag) override;
  MPI_Request post_receive(void* data, std::size_t capacity, int source, int tag) override;
  std::vector<ReceivedMessage> wait(std::vector<MPI_Request>& receives, std::vector<MPI_Request>& sends) override;
  void all_reduce_sum(std::vector<std::uint64_t>& values) override;
  void all_to_all(const std::vector<std::uint64_t>& send, std::vector<std::uint64_t>& receive) override;
  void gather_bytes(const void* mine, std::size_t bytes, void* all) override;
  void barrier() override;
  void finish() override;
  MPI_Comm comm() const override { return comm_; }

 private:
  struct Outgoing {
    std::vector<std::uint8_t> bytes;
    MPI_Request request = MPI_REQUEST_NULL;
    int peer = 0;
  };
  // How the master turns every rank's part of `part_bytes` (rank order; empty for a rank not
  // taking part) into each rank's answer.
  using Combine = std::vector<std::vector<std::uint8_t>> (*)(const std::vector<std::vector<std::uint8_t>>& parts,
                                                             int ranks, std::size_t part_bytes);

  // One call: this rank's part to the master, every rank's answer back; the master's own answer
  // (or this slave's) is returned. Empty for a rank not taking part.
  std::vector<std::uint8_t> exchange_with_master(const std::vector<std::uint8_t>& mine, std::size_t part_bytes,
                                                 Combine combine);
  // Tests `requests` until all complete: true. Master: false once the deadline passes. Slave: false
  // once the master's abandon arrives (it is then read).
  bool await(std::vector<MPI_Request>& requests, std::vector<MPI_Status>& statuses);
  // The master's side of an abandon, and a slave's once it has read one.
  void abandon_as_master();
  void abandon_as_slave();
  void after_abandon();  // throws FrameAbandoned inside a frame
  void post_control();
  bool control_arrived();                    // a slave: the master's next message is in, not yet read
  std::vector<std::uint8_t> read_control();  // a slave's next message from the master, waited for
  void cancel(std::vector<MPI_Request>& requests);
  MPI_Request send_owned(std::vector<std::uint8_t> bytes, int destination, int tag, std::list<Outgoing>& into);
  void settle_completed(std::list<Outgoing>& sends);
  int coded(int tag, int epoch) const;
  double now() const;

  Channel& channel_;
  MPI_Comm comm_ = MPI_COMM_NULL;
  int rank_ = 0, ranks_ = 0;
  double deadline_s_;
  int epoch_ = 0, max_epoch_ = 0;
  bool in_frame_ = false;
  std::vector<char> live_;
  std::uint64_t dropped_since_ = 0;
  std::uint64_t abandoned_between_frames_ = 0;
  // A slave's standing receive for the master's answers and abandons.
  std::vector<std::uint8_t> control_;
  MPI_Request control_request_ = MPI_REQUEST_NULL;
  MPI_Status control_status_{};
  bool control_ready_ = false;
  std::list<Outgoing> pending_;    // this attempt's sends
  std::list<Outgoing> abandoned_;  // earlier attempts' sends, settled at finish
};

}  // namespace gisim
