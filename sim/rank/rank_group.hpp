#pragma once
// The ranks a design's frame runs over, and the calls it makes among them: point-to-point messages
// and the few collectives of the frame cycle (all-reduce, all-to-all, gather, barrier). Two kinds:
// CollectiveGroup, every rank of the cell through its channel's MPI collectives (any back end), and
// StragglerGroup (rank/straggler_group.hpp), the ranks still answering, on the wall clock (MPICH).
#include "rank/channel.hpp"

#include <mpi.h>

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace gisim {

// Thrown on every rank still taking part when a frame is abandoned because a rank stopped
// answering; the design runs the frame again over the ranks left (StragglerGroup::in_frame).
struct FrameAbandoned : std::runtime_error {
  FrameAbandoned() : std::runtime_error("the frame was abandoned: a rank stopped answering") {}
};

class RankGroup {
 public:
  virtual ~RankGroup() = default;

  // Whether `rank` still takes part (a rank dropped as a straggler does not; it sits out the cell).
  virtual bool takes_part(int rank) const = 0;
  // The MPI tag a design's `tag` has in this group now (messages of an abandoned frame never match).
  virtual int tag(int design_tag) const = 0;

  virtual void send(const void* data, std::size_t bytes, int destination, int tag) = 0;
  virtual ReceivedMessage receive(void* data, std::size_t capacity, int source, int tag) = 0;
  virtual MPI_Request post_send(const void* data, std::size_t bytes, int destination, int tag) = 0;
  virtual MPI_Request post_receive(void* data, std::size_t capacity, int source, int tag) = 0;
  // Completes every receive (in whatever order they arrive), then every send; returns what each
  // receive got, in the order of `receives`. Both vectors are emptied.
  virtual std::vector<ReceivedMessage> wait(std::vector<MPI_Request>& receives, std::vector<MPI_Request>& sends) = 0;

  // Over the ranks taking part; a rank that does not contributes zeros.
  virtual void all_reduce_sum(std::vector<std::uint64_t>& values) = 0;
  virtual void all_to_all(const std::vector<std::uint64_t>& send, std::vector<std::uint64_t>& receive) = 0;
  // Rank 0 gets every rank's `bytes` bytes in rank order into `all` (zeros for a rank not taking part).
  virtual void gather_bytes(const void* mine, std::size_t bytes, void* all) = 0;
  virtual void barrier() = 0;
  // The cell's end, on every rank of the cell: what the group left in flight is settled.
  virtual void finish() {}

  std::uint64_t all_reduce_sum(std::uint64_t mine) {
    std::vector<std::uint64_t> v{mine};
    all_reduce_sum(v);
    return v[0];
  }
  // Rank 0 gets every rank's `mine` in rank order; the others get `all` empty.
  template <class T>
  void gather(const T* mine, std::size_t bytes, std::vector<T>& all) {
    int rank = 0, size = 0;
    MPI_Comm_rank(comm(), &rank);
    MPI_Comm_size(comm(), &size);
    all.assign(rank == 0 ? std::size_t(size) : 0, T{});
    gather_bytes(mine, bytes, rank == 0 ? all.data() : nullptr);
  }
  virtual MPI_Comm comm() const = 0;
};

// Every rank of the cell, through the channel's calls as they are (the modelled stop of
// replicated, and every other design, runs on this one).
class CollectiveGroup final : public RankGroup {
 public:
  explicit CollectiveGroup(Channel& channel) : channel_(channel) {}
  using RankGroup::all_reduce_sum;
  bool takes_part(int) const override { return true; }
  int tag(int design_tag) const override { return design_tag; }
  void send(const void* data, std::size_t bytes, int destination, int tag) override {
    channel_.send(data, bytes, destination, tag);
  }
  ReceivedMessage receive(void* data, std::size_t capacity, int source, int tag) override {
    return channel_.receive(data, capacity, source, tag);
  }
  MPI_Request post_send(const void* data, std::size_t bytes, int destination, int tag) override {
    return channel_.post_send(data, bytes, destination, tag);
  }
  MPI_Request post_receive(void* data, std::size_t capacity, int source, int tag) override {
    return channel_.post_receive(data, capacity, source, tag);
  }
  std::vector<ReceivedMessage> wait(std::vector<MPI_Request>& receives, std::vector<MPI_Request>& sends) override {
    std::vector<ReceivedMessage> got(receives.size());
    for (std::size_t done = 0; done < receives.size(); ++done) {
      int index = 0;
      const ReceivedMessage m = channel_.wait_any_receive(receives, &index);
      got[std::size_t(index)] = m;
    }
    receives.clear();
    channel_.wait_sends(sends);
    return got;
  }
  void all_reduce_sum(std::vector<std::uint64_t>& values) override {
    if (values.size() == 1) values[0] = channel_.all_reduce_sum(values[0]);
    else channel_.all_reduce_sum(values);
  }
  void all_to_all(const std::vector<std::uint64_t>& send, std::vector<std::uint64_t>& receive) override {
    channel_.all_to_all(send, receive);
  }
  void gather_bytes(const void* mine, std::size_t bytes, void* all) override {
    channel_.gather_bytes(mine, bytes, all);
  }
  void barrier() override { channel_.barrier(); }
  MPI_Comm comm() const override { return channel_.comm(); }

 private:
  Channel& channel_;
};

}  // namespace gisim
