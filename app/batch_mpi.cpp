// The batch's ranks over MPI (batch_cluster.h). A message is its length (one 64-bit
// integer) and then its bytes in pieces of at most 1 GiB, all with the message's tag: MPI
// keeps the messages of one sender and tag in order, so the pieces follow their length.
#include "batch_cluster.h"

#include <cstdlib>
#include <stdexcept>

#ifdef LIGHTWELL_HAVE_MPI
// MPI's C interface only: the deprecated C++ bindings need a library of their own.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>

#include <algorithm>
#include <cstdint>
#endif

namespace lw::app::batch_run {

bool launched_by_mpi() {
  // Open MPI's mpirun, and PMIx or PMI-2 launchers (srun, Hydra).
  for (const char *v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
    if (std::getenv(v)) return true;
  return false;
}

#ifdef LIGHTWELL_HAVE_MPI

namespace {

constexpr std::uint64_t kPiece = std::uint64_t(1) << 30;

class MpiCluster final : public Cluster {
public:
  MpiCluster() {
    int provided = 0;
    // Only the main thread calls MPI; the solves run in child processes.
    if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
      throw std::runtime_error("MPI_Init_thread failed");
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
    char name[MPI_MAX_PROCESSOR_NAME] = {};
    int len = 0;
    MPI_Get_processor_name(name, &len);
    host_.assign(name, std::size_t(std::max(0, len)));
  }
  ~MpiCluster() override { MPI_Finalize(); }

  int rank() const override { return rank_; }
  int size() const override { return size_; }
  const std::string &host() const override { return host_; }

  void send(int to, int tag, const std::string &bytes) override {
    const std::uint64_t n = bytes.size();
    MPI_Send(&n, 1, MPI_UINT64_T, to, tag, MPI_COMM_WORLD);
    for (std::uint64_t at = 0; at < n; at += kPiece)
      MPI_Send(bytes.data() + at, int(std::min(kPiece, n - at)), MPI_BYTE, to, tag, MPI_COMM_WORLD);
  }

  bool receive(int &from, int &tag, std::string &bytes) override {
    int flag = 0;
    MPI_Status st;
    MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
    if (!flag) return false;
    from = st.MPI_SOURCE;
    tag = st.MPI_TAG;
    std::uint64_t n = 0;
    MPI_Recv(&n, 1, MPI_UINT64_T, from, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    bytes.assign(n, '\0');
    for (std::uint64_t at = 0; at < n; at += kPiece)
      MPI_Recv(bytes.data() + at, int(std::min(kPiece, n - at)), MPI_BYTE, from, tag, MPI_COMM_WORLD,
               MPI_STATUS_IGNORE);
    return true;
  }

  [[noreturn]] void abort(int code) override {
    MPI_Abort(MPI_COMM_WORLD, code);
    std::_Exit(code);
  }

private:
  int rank_ = 0, size_ = 1;
  std::string host_;
};

}  // namespace

std::unique_ptr<Cluster> join_cluster() {
  if (!launched_by_mpi()) return nullptr;
  return std::make_unique<MpiCluster>();
}

#else

std::unique_ptr<Cluster> join_cluster() {
  if (launched_by_mpi())
    throw std::runtime_error(
        "this lightwell was built without MPI (LIGHTWELL_MPI=OFF), yet an MPI launcher started it: each rank would "
        "run the whole batch; rebuild with libopenmpi-dev installed, or run lightwell batch without mpirun");
  return nullptr;
}

#endif

}  // namespace lw::app::batch_run
