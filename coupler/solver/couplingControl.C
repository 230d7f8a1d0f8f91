/*---------------------------------------------------------------------------*\
    demfoam: locally-averaged CFD-DEM solver (GPL-3.0-or-later)
\*---------------------------------------------------------------------------*/

#include "couplingControl.H"

Foam::label Foam::couplingControl::patchID
(
    const fvMesh& mesh,
    const word& key
) const
{
    const word name(dict_.get<word>(key));
    const label id = mesh.boundaryMesh().findPatchID(name);
    if (id < 0)
    {
        FatalIOErrorInFunction(dict_)
            << "entry '" << key << "': patch '" << name
            << "' is not a patch of the mesh; patches are "
            << mesh.boundaryMesh().names() << exit(FatalIOError);
    }
    return id;
}


Foam::couplingControl::couplingControl
(
    const fvMesh& mesh,
    const word& bridgeOverride
)
:
    dict_
    (
        IOobject
        (
            "couplingProperties",
            mesh.time().constant(),
            mesh,
            IOobject::MUST_READ,
            IOobject::NO_WRITE
        )
    ),
    formulation_(formulationType::PGF),
    bridgeType_(),
    couplingInterval_(dict_.get<label>("couplingInterval")),
    demTimeStep_(dict_.get<scalar>("demTimeStep")),
    inletPatch_(-1),
    outletPatch_(-1),
    timeout_(dict_.getOrDefault<scalar>("bridgeTimeout", 60)),
    bridgeDir_(dict_.getOrDefault<word>("bridgeDir", "bridge"))
{
    const word form(dict_.get<word>("formulation"));
    if (form == "PGF")
    {
        formulation_ = formulationType::PGF;
    }
    else if (form == "FDB")
    {
        formulation_ = formulationType::FDB;
    }
    else
    {
        FatalIOErrorInFunction(dict_)
            << "entry 'formulation': unknown value '" << form
            << "'; allowed: PGF (pressure-gradient force, model A) or "
            << "FDB (fluid-density-based buoyancy, model B)"
            << exit(FatalIOError);
    }

    bridgeType_ =
        bridgeOverride.empty() ? dict_.get<word>("bridge") : bridgeOverride;
    if (bridgeType_ != "file" && bridgeType_ != "mpi" && bridgeType_ != "none")
    {
        FatalIOErrorInFunction(dict_)
            << "entry 'bridge' (or option -bridge): unknown value '"
            << bridgeType_ << "'; allowed: file, mpi, none"
            << exit(FatalIOError);
    }
    if (couplingInterval_ < 1)
    {
        FatalIOErrorInFunction(dict_)
            << "entry 'couplingInterval' = " << couplingInterval_
            << ": must be an integer >= 1 (DEM steps per fluid step)"
            << exit(FatalIOError);
    }
    if (!(demTimeStep_ > 0))
    {
        FatalIOErrorInFunction(dict_)
            << "entry 'demTimeStep' = " << demTimeStep_
            << " s: must be > 0" << exit(FatalIOError);
    }
    if (!(timeout_ > 0))
    {
        FatalIOErrorInFunction(dict_)
            << "entry 'bridgeTimeout' = " << timeout_
            << " s: must be > 0" << exit(FatalIOError);
    }
    inletPatch_ = patchID(mesh, "inletPatch");
    outletPatch_ = patchID(mesh, "outletPatch");
}


void Foam::couplingControl::checkTimeStep(const Time& runTime) const
{
    if (runTime.controlDict().getOrDefault<bool>("adjustTimeStep", false))
    {
        FatalIOErrorInFunction(runTime.controlDict())
            << "entry 'adjustTimeStep' must be 'no': the fluid step is the "
            << "coupling interval (couplingInterval*demTimeStep)"
            << exit(FatalIOError);
    }
    const scalar dtf = runTime.deltaTValue();
    const scalar dtc = couplingTime();
    if (mag(dtf - dtc) > 1e-9*dtc)
    {
        FatalIOErrorInFunction(runTime.controlDict())
            << "entry 'deltaT' = " << dtf << " s disagrees with the coupling "
            << "interval couplingInterval*demTimeStep = " << couplingInterval_
            << "*" << demTimeStep_ << " = " << dtc
            << " s (constant/couplingProperties); they must be equal"
            << exit(FatalIOError);
    }
}
