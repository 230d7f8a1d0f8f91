/*---------------------------------------------------------------------------*\
    demfoam: locally-averaged CFD-DEM solver (GPL-3.0-or-later)

Class
    Foam::mpiTransport

Description
    MPI bridge: the particle side starts the solver with MPI_Comm_spawn and
    every solver rank talks to the particle side (rank 0 of the remote group)
    over the parent intercommunicator.  The solver's own MPI_COMM_WORLD holds
    only its ranks, which is what Pstream needs.  In a serial run OpenFOAM
    does not start MPI, so this class does.  Waits poll with MPI_Test and
    short sleeps (no busy spin) and give up after bridgeTimeout.

    Tags: 101 hello ints, 102 hello reals, 103 particle -> solver,
    104 solver -> particle.  Message bodies as in bridgeTransport.H, with
    three leading doubles (step, stop, runId) in a particle message and six
    (step, time, p_in, p_out, dp, runId) in a fluid message; the int64 run
    id travels as the bits of its double slot.  Waits also end within 0.1 s
    of the particle side's exit (-partnerPid).

\*---------------------------------------------------------------------------*/

#ifndef mpiTransport_H
#define mpiTransport_H

#include "bridgeTransport.H"
#include <mpi.h>

namespace Foam
{

class mpiTransport
:
    public bridgeTransport
{
    MPI_Comm parent_;
    bool ownMpi_;
    bool connected_;

    //- Wait for a request with short sleeps, FatalError after the timeout
    void wait(MPI_Request& req, const char* what, label step) const;

public:

    mpiTransport(const fvMesh& mesh, const couplingControl& control);

    virtual ~mpiTransport();

    virtual void receive(label step, particleMessage& msg);

    virtual void send(const fluidMessage& msg);

    virtual void finish();
};

} // End namespace Foam

#endif
