#include "rank/receive_buffer.hpp"

#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <new>
#include <utility>

namespace gisim {

namespace {

std::size_t page_bytes() {
  const long page = sysconf(_SC_PAGE_SIZE);
  return page > 0 ? std::size_t(page) : 4096;
}

std::size_t whole_pages(std::size_t bytes) {
  const std::size_t page = page_bytes();
  return (bytes + page - 1) / page * page;
}

}  // namespace

ReceiveBuffer::~ReceiveBuffer() { release(); }

ReceiveBuffer::ReceiveBuffer(ReceiveBuffer&& other) noexcept
    : data_(std::exchange(other.data_, nullptr)),
      capacity_(std::exchange(other.capacity_, 0)),
      written_(std::exchange(other.written_, 0)),
      mapped_(std::exchange(other.mapped_, false)) {}

ReceiveBuffer& ReceiveBuffer::operator=(ReceiveBuffer&& other) noexcept {
  if (this != &other) {
    release();
    data_ = std::exchange(other.data_, nullptr);
    capacity_ = std::exchange(other.capacity_, 0);
    written_ = std::exchange(other.written_, 0);
    mapped_ = std::exchange(other.mapped_, false);
  }
  return *this;
}

void ReceiveBuffer::release() {
  if (data_ && mapped_) munmap(data_, capacity_);
  if (data_ && !mapped_) delete[] data_;
  data_ = nullptr;
  capacity_ = written_ = 0;
  mapped_ = false;
}

void ReceiveBuffer::reserve(std::size_t bytes) {
  if (data_ && bytes <= capacity_) return;
  // Twice the old bound at least, so a bound that creeps up round by round is re-reserved rarely;
  // address space costs nothing until written.
  const std::size_t wanted = std::max({bytes, 2 * capacity_, std::size_t(1)});
  release();
  // Below a page, a mapping of its own would commit a whole page at the first message: thousands
  // of ranks in one SMPI process each holding a page for a few bytes. The heap packs them.
  if (wanted < page_bytes()) {
    data_ = new std::uint8_t[wanted]();  // zeroed, as a fresh mapping reads
    capacity_ = wanted;
    return;
  }
  // MAP_NORESERVE: the bound is not charged against the overcommit budget, only written pages are.
  void* p =
      mmap(nullptr, whole_pages(wanted), PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
  if (p == MAP_FAILED) throw std::bad_alloc();
  data_ = static_cast<std::uint8_t*>(p);
  capacity_ = whole_pages(wanted);
  mapped_ = true;
}

void ReceiveBuffer::note_received(std::size_t bytes) { written_ = std::max(written_, std::min(bytes, capacity_)); }

std::size_t ReceiveBuffer::held_bytes() const { return whole_pages(written_); }

}  // namespace gisim
