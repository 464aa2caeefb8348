#pragma once
// A receive buffer for messages whose size the receiver learns only when they arrive (no probing:
// see channel.hpp). The bound a receive must offer can be far above what arrives (a slave may be
// sent every photon of a frame; a batch may store one hit per bounce of every photon), so the bound
// is reserved as address space only, and memory is committed page by page by the bytes messages
// really write (the kernel maps an anonymous page at its first write). A rank therefore holds what
// it received, not the bound, and setting the buffer up writes nothing. A bound below a page comes
// from the heap instead. held_bytes() counts whole pages either way: what a rank of its own holds.
#include <cstddef>
#include <cstdint>

namespace gisim {

class ReceiveBuffer {
 public:
  ReceiveBuffer() = default;
  ~ReceiveBuffer();
  ReceiveBuffer(ReceiveBuffer&& other) noexcept;
  ReceiveBuffer& operator=(ReceiveBuffer&& other) noexcept;
  ReceiveBuffer(const ReceiveBuffer&) = delete;
  ReceiveBuffer& operator=(const ReceiveBuffer&) = delete;

  // Makes room for a message of up to `bytes`. A larger bound replaces the reservation (whatever the
  // old one held is gone: call it before posting the receive, never between receive and use).
  // Throws std::bad_alloc when the address space cannot be reserved.
  void reserve(std::size_t bytes);
  // After a receive of `bytes` into data(): the pages written so far.
  void note_received(std::size_t bytes);

  std::uint8_t* data() { return data_; }
  const std::uint8_t* data() const { return data_; }
  std::size_t capacity() const { return capacity_; }
  // Memory the messages committed: the largest message since the reservation, in whole pages.
  std::size_t held_bytes() const;

 private:
  void release();

  std::uint8_t* data_ = nullptr;
  std::size_t capacity_ = 0;  // reserved: a whole number of pages when mapped
  std::size_t written_ = 0;   // high-water mark of received bytes
  bool mapped_ = false;       // an anonymous mapping (else a heap block)
};

}  // namespace gisim
