#include "rank/channel.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace gisim {

namespace {
int checked_count(std::size_t bytes) {
  if (bytes > std::size_t(INT_MAX))
    throw std::runtime_error("message of " + std::to_string(bytes) + " bytes exceeds MPI's int count limit");
  return int(bytes);
}
// A receive's capacity is only a bound: no message is larger than INT_MAX bytes (sends are checked),
// so a larger bound is offered as INT_MAX.
int receive_count(std::size_t capacity) { return capacity > std::size_t(INT_MAX) ? INT_MAX : int(capacity); }

// A sampled payload's wire form starts with its real size.
using PayloadLength = std::uint64_t;
}  // namespace

Channel::Channel(MPI_Comm comm, double message_overhead_s, bool measure_time)
    : comm_(comm), message_overhead_s_(message_overhead_s), measure_time_(measure_time) {
  reset_counters();
}

void Channel::reset_counters() { counters_ = TrafficCounters{}; }

std::uint64_t Channel::bytes_with(int peer) const {
  const auto it = counters_.bytes_with_peer.find(peer);
  return it == counters_.bytes_with_peer.end() ? 0 : it->second;
}

void Channel::scale_payloads(double weight, std::vector<int> tags) {
  if (!(weight >= 1.0)) throw std::invalid_argument("payload weight " + std::to_string(weight) + " is below 1");
  payload_weight_ = weight;
  payload_tags_ = std::move(tags);
}

std::size_t Channel::wire_bytes(std::size_t payload_bytes) const {
  if (payload_weight_ == 1.0 || payload_bytes == 0) return payload_bytes;
  const auto scaled = std::size_t(std::llround(double(payload_bytes) * payload_weight_));
  return std::max(payload_bytes + sizeof(PayloadLength), scaled);
}

bool Channel::carries_payload(int tag) const {
  return payload_weight_ != 1.0 && std::find(payload_tags_.begin(), payload_tags_.end(), tag) != payload_tags_.end();
}

bool Channel::may_carry_payload(int tag) const {
  return payload_weight_ != 1.0 && (tag == MPI_ANY_TAG || carries_payload(tag));
}

const void* Channel::to_wire(const void* data, std::size_t& bytes, int tag, std::vector<std::uint8_t>& wire) const {
  if (!carries_payload(tag) || bytes == 0) return data;
  wire.assign(wire_bytes(bytes), 0);
  const PayloadLength length = bytes;
  std::memcpy(wire.data(), &length, sizeof length);
  std::memcpy(wire.data() + sizeof length, data, bytes);
  bytes = wire.size();
  return wire.data();
}

std::size_t Channel::from_wire(const std::uint8_t* wire, std::size_t wire_count, int tag, void* data,
                               std::size_t capacity) const {
  std::size_t bytes = wire_count;
  const std::uint8_t* payload = wire;
  if (carries_payload(tag) && wire_count > 0) {
    PayloadLength length = 0;
    if (wire_count < sizeof length)
      throw std::runtime_error("a sampled payload of " + std::to_string(wire_count) + " bytes has no length");
    std::memcpy(&length, wire, sizeof length);
    if (length + sizeof length > wire_count)
      throw std::runtime_error("a sampled payload says " + std::to_string(length) + " bytes in a message of " +
                               std::to_string(wire_count));
    bytes = std::size_t(length);
    payload = wire + sizeof length;
  }
  if (bytes > capacity)
    throw std::runtime_error("a message of " + std::to_string(bytes) + " bytes overflows a receive of " +
                             std::to_string(capacity));
  if (bytes > 0) std::memcpy(data, payload, bytes);
  return bytes;
}

void Channel::send(const void* data, std::size_t bytes, int destination, int tag) {
  const double start = now();
  charge_overhead();
  pending_.flush();
  data = to_wire(data, bytes, tag, send_wire_);
  pacing_.before_send(std::int64_t(bytes));
  shaping_.before_send(std::int64_t(bytes), destination, tag);
  if (busy_polls()) {
    MPI_Request request;
    MPI_Isend(data, checked_count(bytes), MPI_BYTE, destination, tag, comm_, &request);
    wait(&request, MPI_STATUS_IGNORE);
  } else {
    MPI_Send(data, checked_count(bytes), MPI_BYTE, destination, tag, comm_);
  }
  count_send_time(start);
  note_sent(bytes, destination, tag);
}

void Channel::note_sent(std::size_t bytes, int destination, int tag) {
  counters_.messages_sent += 1;
  counters_.bytes_sent += bytes;
  counters_.bytes_with_peer[destination] += bytes;
  if (trace_) trace_->message(true, destination, tag, bytes, RankTrace::now());
}

void Channel::set_trace(RankTrace* trace) {
  if (trace && !measure_time_) throw std::logic_error("a trace needs the channel's time measured");
  trace_ = trace;
  pending_.set_trace(trace);
}

void Channel::count_send_time(double start) {
  const double end = now();
  counters_.send_s += end - start;
  if (trace_) trace_->span(SpanKind::Send, start, end);
}

void Channel::note_receive_wait(double start, double end) {
  counters_.receive_s += end - start;
  if (trace_) trace_->span(SpanKind::Receive, start, end);
}

ReceivedMessage Channel::note_received(const MPI_Status& status) {
  ReceivedMessage m;
  count_received(status, &m);
  return m;
}

void Channel::count_received(const MPI_Status& status, ReceivedMessage* out) {
  int count = 0;
  MPI_Get_count(&status, MPI_BYTE, &count);
  shaping_.after_receive(status.MPI_SOURCE, status.MPI_TAG);
  charge_overhead();
  counters_.messages_received += 1;
  counters_.bytes_received += std::uint64_t(count);
  counters_.bytes_with_peer[status.MPI_SOURCE] += std::uint64_t(count);
  *out = ReceivedMessage{std::size_t(count), status.MPI_TAG, status.MPI_SOURCE};
  if (trace_) trace_->message(false, status.MPI_SOURCE, status.MPI_TAG, std::uint64_t(count), RankTrace::now());
}

ReceivedMessage Channel::receive(void* data, std::size_t capacity, int source, int tag) {
  MPI_Status status;
  const double start = now();
  pending_.flush();
  const bool wired = may_carry_payload(tag);
  std::size_t into_capacity = capacity;
  void* into = data;
  if (wired) {
    into_capacity = wire_bytes(capacity);
    receive_wire_.reserve(into_capacity);
    into = receive_wire_.data();
  }
  if (busy_polls()) {
    MPI_Request request;
    MPI_Irecv(into, receive_count(into_capacity), MPI_BYTE, source, tag, comm_, &request);
    wait(&request, &status);
  } else {
    MPI_Recv(into, receive_count(into_capacity), MPI_BYTE, source, tag, comm_, &status);
  }
  ReceivedMessage m;
  count_received(status, &m);
  if (wired) m.bytes = from_wire(receive_wire_.data(), m.bytes, m.tag, data, capacity);
  count_receive_time(start);
  return m;
}

MPI_Request Channel::post_send(const void* data, std::size_t bytes, int destination, int tag) {
  const double start = now();
  charge_overhead();
  pending_.flush();
  MPI_Request request;
  std::vector<std::uint8_t> wire;
  data = to_wire(data, bytes, tag, wire);
  pacing_.before_send(std::int64_t(bytes));
  shaping_.before_send(std::int64_t(bytes), destination, tag);
  MPI_Isend(data, checked_count(bytes), MPI_BYTE, destination, tag, comm_, &request);
  if (!wire.empty()) posted_sends_.emplace(request, std::move(wire));
  count_send_time(start);
  note_sent(bytes, destination, tag);
  return request;
}

MPI_Request Channel::post_receive(void* data, std::size_t capacity, int source, int tag) {
  MPI_Request request;
  pending_.flush();
  if (!may_carry_payload(tag)) {
    MPI_Irecv(data, receive_count(capacity), MPI_BYTE, source, tag, comm_, &request);
    return request;
  }
  PostedReceive posted{data, capacity, ReceiveBuffer()};
  posted.wire.reserve(wire_bytes(capacity));
  MPI_Irecv(posted.wire.data(), receive_count(wire_bytes(capacity)), MPI_BYTE, source, tag, comm_, &request);
  posted_receives_.emplace(request, std::move(posted));
  return request;
}

void Channel::wait_sends(std::vector<MPI_Request>& requests) {
  if (requests.empty()) return;
  const double start = now();
  pending_.flush();
  // Only where sends were posted from wire buffers (sampled payloads): the handles, to free those.
  const std::vector<MPI_Request> posted = posted_sends_.empty() ? std::vector<MPI_Request>() : requests;
  if (busy_polls())
    for (auto& request : requests) wait(&request, MPI_STATUS_IGNORE);
  else MPI_Waitall(int(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
  for (const MPI_Request& request : posted) posted_sends_.erase(request);
  count_send_time(start);
  requests.clear();
}

ReceivedMessage Channel::wait_any_receive(std::vector<MPI_Request>& requests, int* index) {
  MPI_Status status;
  const double start = now();
  pending_.flush();
  // Only where receives were posted into wire buffers (sampled payloads): the handles, to find its own.
  const std::vector<MPI_Request> posted = posted_receives_.empty() ? std::vector<MPI_Request>() : requests;
  wait_any(requests, index, &status);
  if (*index == MPI_UNDEFINED) throw std::logic_error("wait_any_receive: no active request");
  ReceivedMessage m;
  count_received(status, &m);
  const auto wired = posted.empty() ? posted_receives_.end() : posted_receives_.find(posted[std::size_t(*index)]);
  if (wired != posted_receives_.end()) {
    PostedReceive& r = wired->second;
    m.bytes = from_wire(r.wire.data(), m.bytes, m.tag, r.data, r.capacity);
    posted_receives_.erase(wired);
  }
  count_receive_time(start);
  return m;
}

void Channel::barrier() {
  pending_.flush();
  if (busy_polls()) {
    MPI_Request request;
    MPI_Ibarrier(comm_, &request);
    wait(&request, MPI_STATUS_IGNORE);
  } else {
    MPI_Barrier(comm_);
  }
}

void Channel::wait(MPI_Request* request, MPI_Status* status) {
  if (!busy_polls()) {
    MPI_Wait(request, status);
    return;
  }
  for (int done = 0;;) {
    MPI_Test(request, &done, status);
    if (done) return;
    after_failed_test();
  }
}

void Channel::after_failed_test() {
  if (ticks_.active()) pause_before_next_test(ticks_);
  else charge_compute_seconds(poll_slice_s_);
}

void Channel::wait_any(std::vector<MPI_Request>& requests, int* index, MPI_Status* status) {
  if (!busy_polls()) {
    MPI_Waitany(int(requests.size()), requests.data(), index, status);
    return;
  }
  for (int done = 0;;) {
    MPI_Testany(int(requests.size()), requests.data(), index, &done, status);
    if (done) return;
    after_failed_test();
  }
}

std::uint64_t Channel::all_reduce_sum(std::uint64_t mine) {
  const double start = now();
  charge_overhead();
  pending_.flush();
  std::uint64_t sum = 0;
  MPI_Allreduce(&mine, &sum, 1, MPI_UINT64_T, MPI_SUM, comm_);
  count_receive_time(start);
  return sum;
}

void Channel::all_reduce_sum(std::vector<std::uint64_t>& values) {
  const double start = now();
  charge_overhead();
  pending_.flush();
  const std::vector<std::uint64_t> mine = values;
  MPI_Allreduce(mine.data(), values.data(), checked_count(values.size()), MPI_UINT64_T, MPI_SUM, comm_);
  count_receive_time(start);
}

void Channel::all_to_all(const std::vector<std::uint64_t>& send, std::vector<std::uint64_t>& receive) {
  const double start = now();
  charge_overhead();
  pending_.flush();
  receive.assign(send.size(), 0);
  MPI_Alltoall(send.data(), 1, MPI_UINT64_T, receive.data(), 1, MPI_UINT64_T, comm_);
  count_receive_time(start);
}

void Channel::gather_bytes(const void* mine, std::size_t bytes, void* all) {
  const double start = now();
  charge_overhead();
  pending_.flush();
  MPI_Gather(mine, checked_count(bytes), MPI_BYTE, all, checked_count(bytes), MPI_BYTE, 0, comm_);
  count_receive_time(start);
}

}  // namespace gisim
