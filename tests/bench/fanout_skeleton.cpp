// A plain SMPI skeleton of the worst-case frame's messages (section 5.1, Fig. 5), with none of
// gisim's machinery: no run plan, no channel, no records, no per-cell communicators. It is the
// baseline tools/bench_scale.sh compares gisim's wall time and memory with.
//
// usage: fanout_skeleton PHOTONS FRAMES BOUNCE_LIMIT ELEMENT_BYTES [MESSAGE_S ELEMENT_S]
// Per frame and slave, as gisim's worst case: bounce_limit+1 photon messages out, bounce_limit
// bounced-photon messages and bounce_limit+1 hit messages back; one barrier ends the frame.
// MESSAGE_S and ELEMENT_S (simulated seconds on a 1 Gflop/s reference core, both > 0): the skeleton
// also charges gisim's modelled compute, a software cost per message and per element, at the points
// where gisim's worst case charges it, and starts each frame with gisim's barrier. Then it runs
// gisim's simulated timeline with none of gisim's code: what SimGrid costs for that timeline.
#include <mpi.h>

#include <cstdio>
#include <cstdlib>
#include <vector>

namespace {

long long share_of(long long photons, int slaves, int slave) {
  const long long base = photons / slaves, extra = photons % slaves;
  return base + (slave <= extra ? 1 : 0);
}

// Modelled compute not yet charged: like gisim's, charges between two MPI calls run as one execution.
class PendingCompute {
 public:
  void add(double seconds) { pending_s_ += seconds; }
  void flush() {
    if (pending_s_ > 0) smpi_execute_flops(pending_s_ * 1e9);
    pending_s_ = 0;
  }

 private:
  double pending_s_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0, size = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  const bool modelled = argc == 7;
  const double message_s = modelled ? std::atof(argv[5]) : 0.0, element_s = modelled ? std::atof(argv[6]) : 0.0;
  if ((argc != 5 && !modelled) || size < 2 || (modelled && !(message_s > 0 && element_s > 0))) {
    if (rank == 0)
      std::fprintf(stderr,
                   "usage: fanout_skeleton PHOTONS FRAMES BOUNCE_LIMIT ELEMENT_BYTES [MESSAGE_S ELEMENT_S] (2+ ranks; "
                   "MESSAGE_S and ELEMENT_S > 0)\n");
    MPI_Abort(MPI_COMM_WORLD, 2);
  }
  const long long photons = std::atoll(argv[1]);
  const int frames = std::atoi(argv[2]), limit = std::atoi(argv[3]), bytes = std::atoi(argv[4]);
  const int slaves = size - 1;
  const long long largest = share_of(photons, slaves, 1);
  std::vector<char> buffer(std::size_t(largest > 0 ? largest : 1) * std::size_t(bytes));
  const int tag_photons = 1, tag_final = 2, tag_bounced = 3, tag_hits = 4;
  PendingCompute compute;
  // A received message of `got` bytes: its software cost and the work on its elements.
  auto charge_received = [&](int got) {
    compute.add(message_s);
    compute.add(element_s * double(got / bytes));
  };
  const double start = MPI_Wtime();
  for (int frame = 0; frame < frames; ++frame) {
    if (modelled) MPI_Barrier(MPI_COMM_WORLD);
    const double frame_start = MPI_Wtime();  // where gisim's frame clock starts
    if (rank == 0) {
      for (int round = 0; round <= limit; ++round) {
        const bool final_round = round == limit;
        for (int s = 1; s <= slaves; ++s) {
          const long long n = share_of(photons, slaves, s);
          if (n == 0) continue;
          compute.add(element_s * double(n) + message_s);  // pack, then the send's own cost
          compute.flush();
          MPI_Send(buffer.data(), int(n * bytes), MPI_BYTE, s, final_round ? tag_final : tag_photons, MPI_COMM_WORLD);
        }
        for (int s = 1; s <= slaves; ++s) {
          if (share_of(photons, slaves, s) == 0) continue;
          MPI_Status status;
          int got = 0;
          if (!final_round) {
            compute.flush();
            MPI_Recv(buffer.data(), int(buffer.size()), MPI_BYTE, s, tag_bounced, MPI_COMM_WORLD, &status);
            MPI_Get_count(&status, MPI_BYTE, &got);
            charge_received(got);
          }
          compute.flush();
          MPI_Recv(buffer.data(), int(buffer.size()), MPI_BYTE, s, tag_hits, MPI_COMM_WORLD, &status);
          MPI_Get_count(&status, MPI_BYTE, &got);
          charge_received(got);
        }
      }
    } else if (share_of(photons, slaves, rank) > 0) {
      for (;;) {
        MPI_Status status;
        compute.flush();
        MPI_Recv(buffer.data(), int(buffer.size()), MPI_BYTE, 0, MPI_ANY_TAG, MPI_COMM_WORLD, &status);
        int got = 0;
        MPI_Get_count(&status, MPI_BYTE, &got);
        charge_received(got);  // the receive's cost and unpacking
        const double elements = double(got / bytes);
        if (status.MPI_TAG != tag_final) {
          compute.add(element_s * elements + message_s);  // pack the bounced photons, send
          compute.flush();
          MPI_Send(buffer.data(), got, MPI_BYTE, 0, tag_bounced, MPI_COMM_WORLD);
        }
        compute.add(element_s * elements + message_s);  // pack the hits, send
        compute.flush();
        MPI_Send(buffer.data(), got, MPI_BYTE, 0, tag_hits, MPI_COMM_WORLD);
        if (status.MPI_TAG == tag_final) break;
      }
    }
    compute.flush();
    MPI_Barrier(MPI_COMM_WORLD);
    if (rank == 0) std::printf("fanout_skeleton frame %d: %.17g s simulated\n", frame, MPI_Wtime() - frame_start);
  }
  if (rank == 0)
    std::printf("fanout_skeleton: %d slaves, %lld photons, %d frames: %.6f s simulated\n", slaves, photons, frames,
                MPI_Wtime() - start);
  MPI_Finalize();
  return 0;
}
