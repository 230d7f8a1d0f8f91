/*---------------------------------------------------------------------------*\
    demfoam: locally-averaged CFD-DEM solver (GPL-3.0-or-later)

Namespace
    Foam::bridgeStartup

Description
    What the solver does with its bridge before OpenFOAM parses anything, so
    that no start-up failure can leave the particle side waiting:

    - '-bridge mpi' (serial): MPI is initialised first thing.  The particle
      side's MPI_Comm_spawn returns only once every child has called
      MPI_Init; a FatalError before that (a missing 0/U, a bad dictionary)
      would leave it blocked forever.  After MPI_Init such an error shows in
      the log and as a dead pid, which the particle side polls.  With
      -parallel OpenFOAM initialises MPI itself before reading the case.
    - '-partnerPid P': the particle side's pid.  The solver dies with its
      parent process (PR_SET_PDEATHSIG) and its bridge waits check that P is
      still alive, so an orphan never outlives its partner by more than a
      fraction of a second (also when mpirun or orted is the parent).
    - '-runId R': the run's 64-bit id, chosen by the particle side; every
      bridge message carries it and a message of another run is refused.

\*---------------------------------------------------------------------------*/

#ifndef bridgeStartup_H
#define bridgeStartup_H

#include <cstdint>

namespace Foam
{
namespace bridgeStartup
{

//- Read -bridge, -parallel, -runId and -partnerPid from argv; set the
//  parent-death signal; initialise MPI for a serial '-bridge mpi' run.
//  Call first in main().
void init(int argc, char* argv[]);

//- The run id given with -runId (0 when none)
int64_t runId();

//- True when -partnerPid was given and that process has exited.  Checks at
//  most every 0.1 s (cheap enough for the bridge wait loops).
bool partnerGone();

//- The pid given with -partnerPid (0 when none)
long partnerPid();

//- True when init() called MPI_Init (so the solver must finalise it)
bool ownsMpi();

} // End namespace bridgeStartup
} // End namespace Foam

#endif
