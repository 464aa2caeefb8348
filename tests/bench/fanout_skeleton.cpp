// A plain SMPI skeleton of the worst-case frame's messages (section 5.1, Fig. 5), with none of
// gisim's machinery: no run plan, no channel, no records, no per-cell communicators. It is the
// baseline tools/bench_scale.sh compares gisim's wall time and memory with.
//
// usage: fanout_skeleton PHOTONS FRAMES BOUNCE_LIMIT ELEMENT_BYTES
// Per frame and slave, as gisim's worst case: bounce_limit+1 photon messages out, bounce_limit
// bounced-photon messages and bounce_limit+1 hit messages back; one barrier ends the frame.
#include <mpi.h>

#include <cstdio>
#include <cstdlib>
#include <vector>

namespace {

long long share_of(long long photons, int slaves, int slave) {
  const long long base = photons / slaves, extra = photons % slaves;
  return base + (slave <= extra ? 1 : 0);
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0, size = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (argc != 5 || size < 2) {
    if (rank == 0)
      std::fprintf(stderr, "usage: fanout_skeleton PHOTONS FRAMES BOUNCE_LIMIT ELEMENT_BYTES (2+ ranks)\n");
    MPI_Abort(MPI_COMM_WORLD, 2);
  }
  const long long photons = std::atoll(argv[1]);
  const int frames = std::atoi(argv[2]), limit = std::atoi(argv[3]), bytes = std::atoi(argv[4]);
  const int slaves = size - 1;
  const long long largest = share_of(photons, slaves, 1);
  std::vector<char> buffer(std::size_t(largest > 0 ? largest : 1) * std::size_t(bytes));
  const int tag_photons = 1, tag_final = 2, tag_bounced = 3, tag_hits = 4;
  double start = MPI_Wtime();
  for (int frame = 0; frame < frames; ++frame) {
    if (rank == 0) {
      for (int round = 0; round <= limit; ++round) {
        const bool final_round = round == limit;
        for (int s = 1; s <= slaves; ++s) {
          const long long n = share_of(photons, slaves, s);
          if (n > 0)
            MPI_Send(buffer.data(), int(n * bytes), MPI_BYTE, s, final_round ? tag_final : tag_photons, MPI_COMM_WORLD);
        }
        for (int s = 1; s <= slaves; ++s) {
          if (share_of(photons, slaves, s) == 0) continue;
          if (!final_round)
            MPI_Recv(buffer.data(), int(buffer.size()), MPI_BYTE, s, tag_bounced, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
          MPI_Recv(buffer.data(), int(buffer.size()), MPI_BYTE, s, tag_hits, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        }
      }
    } else if (share_of(photons, slaves, rank) > 0) {
      for (;;) {
        MPI_Status status;
        MPI_Recv(buffer.data(), int(buffer.size()), MPI_BYTE, 0, MPI_ANY_TAG, MPI_COMM_WORLD, &status);
        int got = 0;
        MPI_Get_count(&status, MPI_BYTE, &got);
        if (status.MPI_TAG != tag_final) MPI_Send(buffer.data(), got, MPI_BYTE, 0, tag_bounced, MPI_COMM_WORLD);
        MPI_Send(buffer.data(), got, MPI_BYTE, 0, tag_hits, MPI_COMM_WORLD);
        if (status.MPI_TAG == tag_final) break;
      }
    }
    MPI_Barrier(MPI_COMM_WORLD);
  }
  if (rank == 0)
    std::printf("fanout_skeleton: %d slaves, %lld photons, %d frames: %.6f s simulated\n", slaves, photons, frames,
                MPI_Wtime() - start);
  MPI_Finalize();
  return 0;
}
