/*---------------------------------------------------------------------------*\
    demfoam: locally-averaged CFD-DEM solver (GPL-3.0-or-later)

Class
    Foam::fileTransport

Description
    File bridge: one binary file per message in <case>/<bridgeDir>/.
    Every file is written as name.tmp and renamed, so a reader never sees a
    partial file; the step number is in the name and in the header.
      hello.<rank>        solver -> particle side, once
      in.<step>           particle side -> solver (global cell order)
      out.<step>.<rank>   solver -> particle side (this rank's cells)
    The particle side removes files it has consumed.  Waiting polls with
    sleeps growing from 50 us to 2 ms and gives up after bridgeTimeout, or
    within 0.1 s of the particle side's exit (-partnerPid).
    Headers: in int64[5] (magic, runId, step, nCells, stop),
    out int64[5] (magic, runId, step, nLocal, nProcs) + float64[4]
    (time, p_in, p_out, dp).

\*---------------------------------------------------------------------------*/

#ifndef fileTransport_H
#define fileTransport_H

#include "bridgeTransport.H"

namespace Foam
{

class fileTransport
:
    public bridgeTransport
{
    fileName dir_;

    //- Write bytes to dir_/name atomically (tmp + rename)
    void writeAtomic
    (
        const word& name,
        const std::vector<std::pair<const void*, size_t>>& parts
    ) const;

public:

    fileTransport(const fvMesh& mesh, const couplingControl& control);

    virtual void receive(label step, particleMessage& msg);

    virtual void send(const fluidMessage& msg);
};

} // End namespace Foam

#endif
