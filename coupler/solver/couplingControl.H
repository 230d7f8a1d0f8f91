/*---------------------------------------------------------------------------*\
    demfoam: locally-averaged CFD-DEM solver (GPL-3.0-or-later)

Class
    Foam::couplingControl

Description
    The entries of constant/couplingProperties that tie the fluid step to the
    particle side: momentum formulation, bridge type, coupling interval and
    the patches of the pressure-drop log.  Every entry is checked at start-up
    so that a wrong or missing one stops the run before any work is done.

    couplingProperties:
    \verbatim
        formulation      PGF;       // PGF (model A) | FDB (model B)
        bridge           file;      // file | mpi | none (-bridge overrides)
        couplingInterval 50;        // DEM steps per fluid step (integer >= 1)
        demTimeStep      2e-5;      // DEM time step [s]
        inletPatch       inlet;     // pressure-drop log: p_in - p_out
        outletPatch      outlet;
        bridgeTimeout    60;        // [s] optional, wait limit for the partner
        bridgeDir        bridge;    // optional, file bridge folder in the case
    \endverbatim

\*---------------------------------------------------------------------------*/

#ifndef couplingControl_H
#define couplingControl_H

#include "fvMesh.H"
#include "IOdictionary.H"
#include "Time.H"

namespace Foam
{

class couplingControl
{
public:

    enum class formulationType { PGF, FDB };

private:

    IOdictionary dict_;
    formulationType formulation_;
    word bridgeType_;
    label couplingInterval_;
    scalar demTimeStep_;
    label inletPatch_;
    label outletPatch_;
    scalar timeout_;
    word bridgeDir_;

    label patchID(const fvMesh& mesh, const word& key) const;

public:

    couplingControl(const fvMesh& mesh, const word& bridgeOverride);

    formulationType formulation() const { return formulation_; }
    bool pgf() const { return formulation_ == formulationType::PGF; }
    word formulationName() const { return pgf() ? "PGF" : "FDB"; }
    const word& bridgeType() const { return bridgeType_; }
    label inletPatch() const { return inletPatch_; }
    label outletPatch() const { return outletPatch_; }
    scalar timeout() const { return timeout_; }
    const word& bridgeDir() const { return bridgeDir_; }

    //- Coupling interval [s] = couplingInterval*demTimeStep
    scalar couplingTime() const { return couplingInterval_*demTimeStep_; }

    //- FatalError unless the fluid step equals the coupling interval
    void checkTimeStep(const Time& runTime) const;
};

} // End namespace Foam

#endif
