/*---------------------------------------------------------------------------*\
    demfoam: locally-averaged CFD-DEM solver (GPL-3.0-or-later)

Class
    Foam::bridgeTransport

Description
    The solver's end of a bridge.  It moves this rank's cell fields to and
    from the particle side; cells are named by their global cell index of the
    undecomposed mesh (cellProcAddressing in a decomposed case).  The solver
    never knows what is on the other side.

    Messages, all float64 / int64 in native (little-endian) byte order:
      hello   int64 [magic, nProcs, rank, nLocal, nGlobal, pid, formulation,
              runId]  int64 [nLocal global cell indices]  float64 [deltaT, rho]
      in      (particle -> solver) runId, step, stop flag,
              eps[n] Ksl[n] Us[3n] f[3n]
      out     (solver -> particle) runId, step, time, p_in, p_out, dp,
              U[3n] p[n] gradp[3n] divTau[3n]
    The file and MPI transports differ only in how the bytes travel.  The
    run id (-runId, bridgeStartup.H) is in every message both ways: a
    message of another run (an orphan solver, a stale file) is a FatalError
    here and a BridgeError on the particle side.

\*---------------------------------------------------------------------------*/

#ifndef bridgeTransport_H
#define bridgeTransport_H

#include "fvMesh.H"
#include "autoPtr.H"
#include "couplingControl.H"

namespace Foam
{

//- What the particle side sends for this rank's cells
struct particleMessage
{
    label step;
    bool stop;
    scalarField eps;
    scalarField Ksl;
    vectorField Us;
    vectorField f;
};

//- What the solver returns for this rank's cells
struct fluidMessage
{
    label step;
    scalar time;
    scalar pIn;
    scalar pOut;
    scalar dp;
    const vectorField* U;
    const scalarField* p;
    const vectorField* gradp;
    const vectorField* divTau;
};

class bridgeTransport
{
protected:

    const fvMesh& mesh_;
    const couplingControl& control_;

    //- Global cell index of each local cell
    labelList globalCells_;
    label nGlobal_;

    //- The hello message as int64 and float64 parts
    List<int64_t> helloInts() const;
    List<double> helloReals() const;

    //- FatalError unless 'got' is this run's id
    void checkRunId(int64_t got, const char* what, label step) const;

    //- FatalError when the particle side's process has exited
    void checkPartner(const char* what, label step) const;

    //- Pack this rank's fields (size 10*nLocal) in message order
    List<double> packFluid(const fluidMessage& msg) const;

    //- Unpack a particle message body (8*n values for the cells in
    //  'cells', n = cells.size(), picked from a body of nBody cells)
    void unpackParticle
    (
        const double* body,
        label nBody,
        const labelUList& cells,
        particleMessage& msg
    ) const;

public:

    static const int64_t magic = 0x31424644;   // "DFB1"

    //- int64 entries of the hello before the cell indices
    static const label helloSize = 8;

    bridgeTransport(const fvMesh& mesh, const couplingControl& control);

    virtual ~bridgeTransport() = default;

    static autoPtr<bridgeTransport> New
    (
        const fvMesh& mesh,
        const couplingControl& control
    );

    label nGlobal() const { return nGlobal_; }

    const labelList& globalCells() const { return globalCells_; }

    //- Receive the fields of step 'step' (blocks up to the timeout)
    virtual void receive(label step, particleMessage& msg) = 0;

    //- Send the fluid state after step 'msg.step'
    virtual void send(const fluidMessage& msg) = 0;

    //- The partner stopped in order: release what is held
    virtual void finish() {}
};

} // End namespace Foam

#endif
