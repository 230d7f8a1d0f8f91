/*---------------------------------------------------------------------------*\
    demfoam: locally-averaged CFD-DEM solver (GPL-3.0-or-later)
\*---------------------------------------------------------------------------*/

#include "bridgeTransport.H"
#include "fileTransport.H"
#include "mpiTransport.H"
#include "labelIOList.H"
#include "polyMesh.H"
#include "bridgeStartup.H"
#include <unistd.h>
#include <string>

Foam::bridgeTransport::bridgeTransport
(
    const fvMesh& mesh,
    const couplingControl& control
)
:
    mesh_(mesh),
    control_(control),
    globalCells_(identity(mesh.nCells())),
    nGlobal_(returnReduce(mesh.nCells(), sumOp<label>()))
{
    if (Pstream::parRun())
    {
        // decomposePar writes the undecomposed index of every local cell
        labelIOList addr
        (
            IOobject
            (
                "cellProcAddressing",
                mesh.facesInstance(),
                polyMesh::meshSubDir,
                mesh,
                IOobject::MUST_READ,
                IOobject::NO_WRITE
            )
        );
        globalCells_ = addr;
        forAll(globalCells_, i)
        {
            if (globalCells_[i] < 0 || globalCells_[i] >= nGlobal_)
            {
                FatalErrorInFunction
                    << "cellProcAddressing entry " << i << " = "
                    << globalCells_[i] << " is outside [0, " << nGlobal_
                    << "): decomposition and mesh disagree"
                    << exit(FatalError);
            }
        }
    }
}


Foam::List<int64_t> Foam::bridgeTransport::helloInts() const
{
    List<int64_t> h(helloSize + globalCells_.size());
    h[0] = magic;
    h[1] = Pstream::nProcs();
    h[2] = Pstream::myProcNo();
    h[3] = globalCells_.size();
    h[4] = nGlobal_;
    h[5] = ::getpid();
    h[6] = control_.pgf() ? 0 : 1;
    h[7] = bridgeStartup::runId();
    forAll(globalCells_, i)
    {
        h[helloSize + i] = globalCells_[i];
    }
    return h;
}


void Foam::bridgeTransport::checkRunId
(
    int64_t got,
    const char* what,
    label step
) const
{
    if (got != bridgeStartup::runId())
    {
        FatalErrorInFunction
            << what << " for step " << step << " carries run id "
            << std::to_string(got).c_str() << "; this solver belongs to run "
            << std::to_string(bridgeStartup::runId()).c_str()
            << ": another run is using this case (or the message is stale)"
            << exit(FatalError);
    }
}


void Foam::bridgeTransport::checkPartner(const char* what, label step) const
{
    if (bridgeStartup::partnerGone())
    {
        FatalErrorInFunction
            << what << " for step " << step << ": the particle side (pid "
            << bridgeStartup::partnerPid() << ") has exited; stopping"
            << exit(FatalError);
    }
}


Foam::List<double> Foam::bridgeTransport::helloReals() const
{
    List<double> r(2);
    r[0] = mesh_.time().deltaTValue();
    const IOdictionary& tp =
        mesh_.lookupObject<IOdictionary>("transportProperties");
    r[1] = dimensionedScalar("rho", dimDensity, tp).value();
    return r;
}


Foam::List<double> Foam::bridgeTransport::packFluid
(
    const fluidMessage& msg
) const
{
    const label n = globalCells_.size();
    List<double> buf(10*n);
    label k = 0;
    const vectorField& U = *msg.U;
    const scalarField& p = *msg.p;
    const vectorField& gp = *msg.gradp;
    const vectorField& dt = *msg.divTau;
    for (label i = 0; i < n; ++i)
    {
        buf[k++] = U[i].x(); buf[k++] = U[i].y(); buf[k++] = U[i].z();
    }
    for (label i = 0; i < n; ++i)
    {
        buf[k++] = p[i];
    }
    for (label i = 0; i < n; ++i)
    {
        buf[k++] = gp[i].x(); buf[k++] = gp[i].y(); buf[k++] = gp[i].z();
    }
    for (label i = 0; i < n; ++i)
    {
        buf[k++] = dt[i].x(); buf[k++] = dt[i].y(); buf[k++] = dt[i].z();
    }
    return buf;
}


void Foam::bridgeTransport::unpackParticle
(
    const double* body,
    label nBody,
    const labelUList& cells,
    particleMessage& msg
) const
{
    const label n = cells.size();
    msg.eps.setSize(n);
    msg.Ksl.setSize(n);
    msg.Us.setSize(n);
    msg.f.setSize(n);
    const double* eps = body;
    const double* Ksl = body + nBody;
    const double* Us = body + 2*nBody;
    const double* f = body + 5*nBody;
    forAll(cells, i)
    {
        const label c = cells[i];
        msg.eps[i] = eps[c];
        msg.Ksl[i] = Ksl[c];
        msg.Us[i] = vector(Us[3*c], Us[3*c + 1], Us[3*c + 2]);
        msg.f[i] = vector(f[3*c], f[3*c + 1], f[3*c + 2]);
    }
}


Foam::autoPtr<Foam::bridgeTransport> Foam::bridgeTransport::New
(
    const fvMesh& mesh,
    const couplingControl& control
)
{
    if (control.bridgeType() == "file")
    {
        return autoPtr<bridgeTransport>(new fileTransport(mesh, control));
    }
    if (control.bridgeType() == "mpi")
    {
        return autoPtr<bridgeTransport>(new mpiTransport(mesh, control));
    }
    return autoPtr<bridgeTransport>();
}
