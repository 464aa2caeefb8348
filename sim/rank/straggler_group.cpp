#include "rank/straggler_group.hpp"

#include "rank/rank_clock.hpp"

#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <thread>

namespace gisim {

namespace {

// The group's own tags, above every design's (tag() refuses a design tag at or above them); each
// is coded with the epoch as tag + kEpochStride * (epoch + 1), so none is below kEpochStride.
constexpr int kTagPart = 90, kTagControl = 91, kTagAck = 92;
constexpr int kEpochStride = 100;
// The cell's end, not coded (below every coded tag): it follows every epoch.
constexpr int kTagSettled = 1, kTagAllSettled = 2;

enum ControlKind : std::uint64_t { kAnswer = 1, kAbandon = 2, kResume = 3 };

// Between two tests of a wait: long enough to leave the core to the ranks sharing it, short
// against a message's latency.
void pause() { std::this_thread::sleep_for(std::chrono::microseconds(50)); }

std::vector<std::uint8_t> with_kind(ControlKind kind, const std::vector<std::uint8_t>& payload) {
  std::vector<std::uint8_t> m(sizeof(std::uint64_t) + payload.size());
  const std::uint64_t k = kind;
  std::memcpy(m.data(), &k, sizeof k);
  if (!payload.empty()) std::memcpy(m.data() + sizeof k, payload.data(), payload.size());
  return m;
}

std::uint64_t kind_of(const std::vector<std::uint8_t>& m) {
  std::uint64_t k = 0;
  if (m.size() >= sizeof k) std::memcpy(&k, m.data(), sizeof k);
  return k;
}

// Sends that a rank dropped for good will never take: their bytes must outlive the cell, since
// MPI may still read them.
std::list<std::vector<std::uint8_t>>& unsettled_bytes() {
  static std::list<std::vector<std::uint8_t>> kept;
  return kept;
}

std::vector<std::uint8_t> as_bytes(const std::vector<std::uint64_t>& v) {
  std::vector<std::uint8_t> b(v.size() * sizeof(std::uint64_t));
  if (!v.empty()) std::memcpy(b.data(), v.data(), b.size());
  return b;
}

std::uint64_t word(const std::vector<std::uint8_t>& b, std::size_t i) {
  std::uint64_t w = 0;
  if ((i + 1) * sizeof w <= b.size()) std::memcpy(&w, b.data() + i * sizeof w, sizeof w);
  return w;
}

std::vector<std::vector<std::uint8_t>> sum_everywhere(const std::vector<std::vector<std::uint8_t>>& parts, int ranks,
                                                      std::size_t part_bytes) {
  const std::size_t words = part_bytes / sizeof(std::uint64_t);
  std::vector<std::uint64_t> sum(words, 0);
  for (const auto& p : parts)
    for (std::size_t i = 0; i < words; ++i) sum[i] += word(p, i);
  return std::vector<std::vector<std::uint8_t>>(std::size_t(ranks), as_bytes(sum));
}

std::vector<std::vector<std::uint8_t>> transpose(const std::vector<std::vector<std::uint8_t>>& parts, int ranks,
                                                 std::size_t) {
  std::vector<std::vector<std::uint8_t>> answers(static_cast<std::size_t>(ranks));
  for (int to = 0; to < ranks; ++to) {
    std::vector<std::uint64_t> column(std::size_t(ranks), 0);
    for (int from = 0; from < ranks; ++from)
      column[std::size_t(from)] = word(parts[std::size_t(from)], std::size_t(to));
    answers[std::size_t(to)] = as_bytes(column);
  }
  return answers;
}

std::vector<std::vector<std::uint8_t>> concatenate_at_master(const std::vector<std::vector<std::uint8_t>>& parts,
                                                             int ranks, std::size_t bytes) {
  std::vector<std::vector<std::uint8_t>> answers(static_cast<std::size_t>(ranks));
  answers[0].assign(bytes * std::size_t(ranks), 0);
  for (int r = 0; r < ranks; ++r)
    if (parts[std::size_t(r)].size() == bytes)
      std::copy(parts[std::size_t(r)].begin(), parts[std::size_t(r)].end(),
                answers[0].begin() + std::ptrdiff_t(bytes) * r);
  return answers;
}

std::vector<std::vector<std::uint8_t>> nothing(const std::vector<std::vector<std::uint8_t>>&, int ranks, std::size_t) {
  return std::vector<std::vector<std::uint8_t>>(std::size_t(ranks));
}

}  // namespace

StragglerGroup::StragglerGroup(Channel& channel, double deadline_s, std::size_t largest_answer_bytes)
    : channel_(channel), deadline_s_(deadline_s) {
  MPI_Comm_dup(channel.comm(), &comm_);
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &ranks_);
  live_.assign(std::size_t(ranks_), 1);
  int* tag_ub = nullptr;
  int found = 0;
  MPI_Comm_get_attr(comm_, MPI_TAG_UB, &tag_ub, &found);
  max_epoch_ = (found && tag_ub ? *tag_ub : 32767) / kEpochStride - 2;
  control_.resize(2 * sizeof(std::uint64_t) + std::max(largest_answer_bytes, std::size_t(ranks_)));
  if (rank_ != 0) post_control();
}

StragglerGroup::~StragglerGroup() = default;

double StragglerGroup::now() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

int StragglerGroup::coded(int tag, int epoch) const { return tag + kEpochStride * (epoch + 1); }

int StragglerGroup::tag(int design_tag) const {
  if (design_tag < 1 || design_tag >= kTagPart)
    throw std::logic_error("StragglerGroup: design tag " + std::to_string(design_tag) + " is outside 1.." +
                           std::to_string(kTagPart - 1));
  return coded(design_tag, epoch_);
}

void StragglerGroup::post_control() {
  MPI_Irecv(control_.data(), int(control_.size()), MPI_BYTE, 0, coded(kTagControl, epoch_), comm_, &control_request_);
}

bool StragglerGroup::control_arrived() {
  if (control_ready_) return true;
  int arrived = 0;
  MPI_Test(&control_request_, &arrived, &control_status_);
  control_ready_ = arrived != 0;
  return control_ready_;
}

std::vector<std::uint8_t> StragglerGroup::read_control() {
  while (!control_arrived()) pause();
  control_ready_ = false;
  int count = 0;
  MPI_Get_count(&control_status_, MPI_BYTE, &count);
  return std::vector<std::uint8_t>(control_.begin(), control_.begin() + count);
}

MPI_Request StragglerGroup::send_owned(std::vector<std::uint8_t> bytes, int destination, int tag,
                                       std::list<Outgoing>& into) {
  into.push_back(Outgoing{std::move(bytes), MPI_REQUEST_NULL, destination});
  Outgoing& o = into.back();
  MPI_Isend(o.bytes.data(), int(o.bytes.size()), MPI_BYTE, destination, tag, comm_, &o.request);
  return o.request;
}

void StragglerGroup::settle_completed(std::list<Outgoing>& sends) {
  for (auto it = sends.begin(); it != sends.end();) {
    int done = 0;
    MPI_Test(&it->request, &done, MPI_STATUS_IGNORE);
    it = done ? sends.erase(it) : std::next(it);
  }
}

void StragglerGroup::cancel(std::vector<MPI_Request>& requests) {
  for (MPI_Request& r : requests) {
    if (r == MPI_REQUEST_NULL) continue;
    MPI_Cancel(&r);
    MPI_Wait(&r, MPI_STATUS_IGNORE);
  }
  requests.clear();
}

bool StragglerGroup::await(std::vector<MPI_Request>& requests, std::vector<MPI_Status>& statuses) {
  statuses.resize(requests.size());
  const double until = now() + deadline_s_;
  for (;;) {
    int done = 1;
    if (!requests.empty()) MPI_Testall(int(requests.size()), requests.data(), &done, statuses.data());
    if (done) return true;
    if (rank_ == 0) {
      if (now() > until) return false;
    } else {
      if (control_arrived()) return false;  // only an abandon comes unasked
    }
    pause();
  }
}

std::vector<std::uint8_t> StragglerGroup::exchange_with_master(const std::vector<std::uint8_t>& mine,
                                                               std::size_t part_bytes, Combine combine) {
  for (;;) {
    if (!takes_part(rank_)) return {};
    if (rank_ != 0) {
      send_owned(mine, 0, coded(kTagPart, epoch_), pending_);
      const std::vector<std::uint8_t> m = read_control();
      post_control();
      if (kind_of(m) == kAnswer) {
        settle_completed(pending_);
        return std::vector<std::uint8_t>(m.begin() + sizeof(std::uint64_t), m.end());
      }
      abandon_as_slave();
      after_abandon();
      continue;
    }
    std::vector<std::vector<std::uint8_t>> parts(static_cast<std::size_t>(ranks_));
    parts[0] = mine;
    std::vector<MPI_Request> requests;
    for (int s = 1; s < ranks_; ++s) {
      if (!takes_part(s)) continue;
      parts[std::size_t(s)].resize(part_bytes);
      requests.emplace_back();
      MPI_Irecv(parts[std::size_t(s)].data(), int(part_bytes), MPI_BYTE, s, coded(kTagPart, epoch_), comm_,
                &requests.back());
    }
    std::vector<MPI_Status> statuses;
    if (!await(requests, statuses)) {
      cancel(requests);
      abandon_as_master();
      after_abandon();
      continue;
    }
    const std::vector<std::vector<std::uint8_t>> answers = combine(parts, ranks_, part_bytes);
    for (int s = 1; s < ranks_; ++s)
      if (takes_part(s))
        send_owned(with_kind(kAnswer, answers[std::size_t(s)]), s, coded(kTagControl, epoch_), pending_);
    settle_completed(pending_);
    settle_completed(abandoned_);
    return answers[0];
  }
}

void StragglerGroup::abandon_as_master() {
  std::vector<int> asked;
  for (int s = 1; s < ranks_; ++s)
    if (takes_part(s)) {
      send_owned(with_kind(kAbandon, {}), s, coded(kTagControl, epoch_), pending_);
      asked.push_back(s);
    }
  std::vector<std::uint64_t> acks(asked.size());
  std::vector<MPI_Request> requests(asked.size());
  for (std::size_t i = 0; i < asked.size(); ++i)
    MPI_Irecv(&acks[i], int(sizeof(std::uint64_t)), MPI_BYTE, asked[i], coded(kTagAck, epoch_), comm_, &requests[i]);
  std::vector<MPI_Status> statuses;
  std::vector<int> lost;
  if (!await(requests, statuses)) {
    for (std::size_t i = 0; i < asked.size(); ++i) {
      int done = 0;
      MPI_Test(&requests[i], &done, MPI_STATUS_IGNORE);
      if (!done) lost.push_back(asked[i]);
    }
    cancel(requests);
  }
  if (lost.empty()) {
    deadline_s_ *= 2;
    std::fprintf(stderr,
                 "gisim_cycle: a reply took longer than the deadline, but every slave answered when asked: %s runs "
                 "again and the deadline is now %g s of wall clock (cycle.replication.reply_deadline_s)\n",
                 in_frame_ ? "the frame" : "the frame cycle's call between frames", deadline_s_);
  }
  for (int s : lost) {
    live_[std::size_t(s)] = 0;
    ++dropped_since_;
    std::fprintf(stderr,
                 "gisim_cycle: slave rank %d gave no answer within %g s of wall clock: it is dropped for the rest of "
                 "the cell and its partition's replicas take its work\n",
                 s, deadline_s_);
  }
  std::fflush(stderr);
  const int asked_epoch = epoch_;
  if (++epoch_ > max_epoch_)
    throw std::runtime_error("more than " + std::to_string(max_epoch_) + " abandoned attempts in one cell");
  std::vector<std::uint8_t> resume(sizeof(std::uint64_t) + live_.size());
  const std::uint64_t epoch = std::uint64_t(epoch_);
  std::memcpy(resume.data(), &epoch, sizeof epoch);
  std::memcpy(resume.data() + sizeof epoch, live_.data(), live_.size());
  for (int s : asked) send_owned(with_kind(kResume, resume), s, coded(kTagControl, asked_epoch), pending_);
  abandoned_.splice(abandoned_.end(), pending_);
}

// The abandon has been read and the standing receive posted again, on the abandoned epoch's tag.
void StragglerGroup::abandon_as_slave() {
  const std::uint64_t epoch = std::uint64_t(epoch_);
  std::vector<std::uint8_t> ack(sizeof epoch);
  std::memcpy(ack.data(), &epoch, sizeof epoch);
  send_owned(ack, 0, coded(kTagAck, epoch_), pending_);
  abandoned_.splice(abandoned_.end(), pending_);
  const std::vector<std::uint8_t> m = read_control();  // the resume, on the abandoned epoch's tag
  if (kind_of(m) != kResume || m.size() != 2 * sizeof(std::uint64_t) + live_.size())
    throw std::logic_error("StragglerGroup: slave " + std::to_string(rank_) + " expected the master's resume");
  epoch_ = int(word(m, 1));
  std::memcpy(live_.data(), m.data() + 2 * sizeof(std::uint64_t), live_.size());
  if (takes_part(rank_)) post_control();
}

void StragglerGroup::after_abandon() {
  if (in_frame_) throw FrameAbandoned();
  ++abandoned_between_frames_;  // the call itself runs again
}

void StragglerGroup::send(const void* data, std::size_t bytes, int destination, int tag) {
  post_send(data, bytes, destination, tag);
  std::vector<MPI_Request> none, sends;
  wait(none, sends);
}

ReceivedMessage StragglerGroup::receive(void* data, std::size_t capacity, int source, int tag) {
  std::vector<MPI_Request> receives{post_receive(data, capacity, source, tag)}, sends;
  return wait(receives, sends)[0];
}

MPI_Request StragglerGroup::post_send(const void* data, std::size_t bytes, int destination, int tag) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  send_owned(std::vector<std::uint8_t>(p, p + bytes), destination, tag, pending_);
  channel_.note_sent(bytes, destination, tag);
  return MPI_REQUEST_NULL;  // the group waits for its own copy (wait)
}

MPI_Request StragglerGroup::post_receive(void* data, std::size_t capacity, int source, int tag) {
  MPI_Request request;
  MPI_Irecv(data, capacity > std::size_t(INT_MAX) ? INT_MAX : int(capacity), MPI_BYTE, source, tag, comm_, &request);
  return request;
}

std::vector<ReceivedMessage> StragglerGroup::wait(std::vector<MPI_Request>& receives, std::vector<MPI_Request>& sends) {
  sends.clear();  // placeholders: the group holds the sends it copied
  if (!takes_part(rank_)) {
    cancel(receives);
    return {};
  }
  const double start = channel_.measures_time() ? rank_clock_s() : 0.0;
  std::vector<MPI_Request> all = receives;
  for (const Outgoing& o : pending_) all.push_back(o.request);
  std::vector<MPI_Status> statuses;
  if (!await(all, statuses)) {
    cancel(receives);
    if (rank_ == 0) {
      abandon_as_master();
    } else {
      const std::vector<std::uint8_t> m = read_control();  // what await saw arrive
      post_control();
      if (kind_of(m) != kAbandon)
        throw std::logic_error("StragglerGroup: slave " + std::to_string(rank_) + " expected the master's abandon");
      abandon_as_slave();
    }
    after_abandon();
    throw std::logic_error("StragglerGroup: a point-to-point wait was abandoned outside a frame");
  }
  pending_.clear();  // every one completed and was freed by the test
  std::vector<ReceivedMessage> got;
  for (std::size_t i = 0; i < receives.size(); ++i) got.push_back(channel_.note_received(statuses[i]));
  receives.clear();
  if (channel_.measures_time()) channel_.note_receive_wait(start, rank_clock_s());
  return got;
}

void StragglerGroup::all_reduce_sum(std::vector<std::uint64_t>& values) {
  const std::size_t words = values.size();
  const std::vector<std::uint8_t> sum =
      exchange_with_master(as_bytes(values), words * sizeof(std::uint64_t), sum_everywhere);
  for (std::size_t i = 0; i < words; ++i) values[i] = word(sum, i);
}

void StragglerGroup::all_to_all(const std::vector<std::uint64_t>& send, std::vector<std::uint64_t>& receive) {
  const std::vector<std::uint8_t> column =
      exchange_with_master(as_bytes(send), send.size() * sizeof(std::uint64_t), transpose);
  receive.assign(send.size(), 0);
  for (std::size_t i = 0; i < receive.size(); ++i) receive[i] = word(column, i);
}

void StragglerGroup::gather_bytes(const void* mine, std::size_t bytes, void* all) {
  const auto* p = static_cast<const std::uint8_t*>(mine);
  const std::vector<std::uint8_t> gathered =
      exchange_with_master(std::vector<std::uint8_t>(p, p + bytes), bytes, concatenate_at_master);
  if (rank_ == 0 && all && !gathered.empty()) std::memcpy(all, gathered.data(), gathered.size());
}

void StragglerGroup::barrier() { exchange_with_master({}, 0, nothing); }

void StragglerGroup::finish() {
  if (control_request_ != MPI_REQUEST_NULL && !control_ready_) {
    MPI_Cancel(&control_request_);
    MPI_Wait(&control_request_, MPI_STATUS_IGNORE);
  }
  std::list<Outgoing> out;
  out.splice(out.end(), pending_);
  out.splice(out.end(), abandoned_);
  const auto settled_with_live = [&] {
    settle_completed(out);
    return std::none_of(out.begin(), out.end(), [&](const Outgoing& o) { return takes_part(o.peer); });
  };
  int live_slaves = 0;
  for (int s = 1; s < ranks_; ++s) live_slaves += takes_part(s) ? 1 : 0;
  // The master waits for the slaves taking part, and for a dropped one that runs again up to one
  // deadline more: its late sends are then taken too.
  int settled = 0, settled_dropped = 0;
  double dropped_until = -1;
  bool reported = false, done = false;
  std::vector<std::uint8_t> scratch;
  while (!done) {
    int flag = 0;
    MPI_Status status;
    MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, comm_, &flag, &status);
    if (flag) {
      int count = 0;
      MPI_Get_count(&status, MPI_BYTE, &count);
      scratch.resize(std::size_t(std::max(count, 1)));
      MPI_Recv(scratch.data(), count, MPI_BYTE, status.MPI_SOURCE, status.MPI_TAG, comm_, MPI_STATUS_IGNORE);
      if (status.MPI_TAG == kTagAllSettled) done = true;
      if (status.MPI_TAG == kTagSettled) (takes_part(status.MPI_SOURCE) ? settled : settled_dropped) += 1;
      continue;
    }
    const bool mine_settled = settled_with_live();
    if (rank_ != 0 && mine_settled && !reported) {
      send_owned({}, 0, kTagSettled, out);
      reported = true;
    }
    if (rank_ == 0 && mine_settled && settled == live_slaves) {
      if (dropped_until < 0) dropped_until = now() + deadline_s_;
      if (settled_dropped == ranks_ - 1 - live_slaves || now() > dropped_until) {
        for (int s = 1; s < ranks_; ++s) send_owned({}, s, kTagAllSettled, out);
        done = true;
      }
    }
    if (!done) pause();
  }
  // What is still in flight goes to a rank that will not take it (a dropped one) or is a last
  // small message MPI finishes on its own: its bytes are kept for MPI, the request let go.
  for (Outgoing& o : out) {
    int complete = 0;
    MPI_Test(&o.request, &complete, MPI_STATUS_IGNORE);
    if (complete) continue;
    MPI_Request_free(&o.request);
    unsettled_bytes().push_back(std::move(o.bytes));
  }
}

}  // namespace gisim
