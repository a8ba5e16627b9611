// Private to app/: the processes of a batch launched by mpirun or srun, as messages of bytes
// between ranks. batch_mpi.cpp implements it with MPI (Open MPI); no MPI type appears here,
// so that the rest of app/ builds the same with or without it.
#pragma once

#include <memory>
#include <string>

namespace lw::app::batch_run {

class Cluster {
public:
  virtual ~Cluster() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  virtual const std::string &host() const = 0;  // this rank's processor name
  // Sends `bytes` (any size) to rank `to`; returns when the buffer may be reused.
  virtual void send(int to, int tag, const std::string &bytes) = 0;
  // The next message that has arrived, from any rank, if any: never waits for one to arrive.
  virtual bool receive(int &from, int &tag, std::string &bytes) = 0;
  // Ends every rank at once (mpirun then exits non-zero): for a rank that cannot go on.
  [[noreturn]] virtual void abort(int code) = 0;
};

// The ranks of this process's MPI job, joined (MPI_Init), or null when the process was not
// started by mpirun or srun. Throws std::runtime_error when it was, but this lightwell was
// built without MPI (LIGHTWELL_MPI=OFF). The job's ranks leave it (MPI_Finalize) when the
// returned object is destroyed.
std::unique_ptr<Cluster> join_cluster();

// Whether the process's environment says that an MPI launcher started it.
bool launched_by_mpi();

}  // namespace lw::app::batch_run
