// Fluid properties: constant/transportProperties  nu [m^2/s], rho [kg/m^3]
IOdictionary transportProperties
(
    IOobject
    (
        "transportProperties",
        runTime.constant(),
        mesh,
        IOobject::MUST_READ,
        IOobject::NO_WRITE
    )
);
const dimensionedScalar nu("nu", dimViscosity, transportProperties);
const dimensionedScalar rho("rho", dimDensity, transportProperties);
if (!(nu.value() > 0) || !(rho.value() > 0))
{
    FatalIOErrorInFunction(transportProperties)
        << "entries 'nu' = " << nu.value() << " m^2/s and 'rho' = "
        << rho.value() << " kg/m^3 must both be > 0" << exit(FatalIOError);
}

#include "readGravitationalAcceleration.H"

Info<< "Reading field p_rgh (pressure less its hydrostatic part) [Pa]\n";
volScalarField p_rgh
(
    IOobject("p_rgh", runTime.timeName(), mesh,
        IOobject::MUST_READ, IOobject::AUTO_WRITE),
    mesh
);
if (p_rgh.dimensions() != dimPressure)
{
    FatalErrorInFunction
        << "field 'p_rgh' has dimensions " << p_rgh.dimensions()
        << "; demfoamSolver needs a physical pressure [Pa] = "
        << dimPressure << exit(FatalError);
}

Info<< "Reading field U (interstitial fluid velocity) [m/s]\n";
volVectorField U
(
    IOobject("U", runTime.timeName(), mesh,
        IOobject::MUST_READ, IOobject::AUTO_WRITE),
    mesh
);

// Interstitial face flux [m^3/s]; eps-weighted flux alphaPhi = epsf*phi
surfaceScalarField phi
(
    IOobject("phi", runTime.timeName(), mesh,
        IOobject::READ_IF_PRESENT, IOobject::AUTO_WRITE),
    fvc::flux(U)
);

// Particle-side fields.  With 'bridge none' they must be in the start time;
// otherwise the bridge sets them each step and a file only supplies BCs.
const bool standalone = (coupling.bridgeType() == "none");
for (const word name : {"eps", "Ksl", "Us", "f"})
{
    if
    (
        standalone
     && !IOobject(name, runTime.timeName(), mesh).typeHeaderOk<regIOobject>
        (
            false
        )
    )
    {
        FatalErrorInFunction
            << "field '" << name << "' is missing in " << runTime.timePath()
            << ": with 'bridge none' eps, Ksl, Us and f are read from the "
            << "start time" << exit(FatalError);
    }
}

#define DEMFOAM_IO(name) \
    IOobject(name, runTime.timeName(), mesh, \
        IOobject::READ_IF_PRESENT, IOobject::AUTO_WRITE)

volScalarField eps
(
    DEMFOAM_IO("eps"), mesh, dimensionedScalar("one", dimless, 1.0),
    zeroGradientFvPatchScalarField::typeName
);
volScalarField Ksl
(
    DEMFOAM_IO("Ksl"), mesh, dimensionedScalar(dimDensity/dimTime, Zero),
    zeroGradientFvPatchScalarField::typeName
);
volVectorField Us
(
    DEMFOAM_IO("Us"), mesh, dimensionedVector(dimVelocity, Zero),
    zeroGradientFvPatchVectorField::typeName
);
volVectorField f
(
    DEMFOAM_IO("f"), mesh, dimensionedVector(dimForce/dimVolume, Zero),
    zeroGradientFvPatchVectorField::typeName
);
#undef DEMFOAM_IO

{
    const struct { const char* name; dimensionSet want, got; } dims[] =
    {
        {"eps", dimless, eps.dimensions()},
        {"Ksl", dimDensity/dimTime, Ksl.dimensions()},
        {"Us", dimVelocity, Us.dimensions()},
        {"f", dimForce/dimVolume, f.dimensions()}
    };
    for (const auto& d : dims)
    {
        if (d.want != d.got)
        {
            FatalErrorInFunction
                << "field '" << d.name << "' has dimensions " << d.got
                << ", expected " << d.want << exit(FatalError);
        }
    }
}

// Weight of the pressure gradient and of the viscous stress in the fluid:
// eps for PGF (model A), 1 for FDB (model B)
volScalarField epsP
(
    IOobject("epsP", runTime.timeName(), mesh),
    coupling.pgf() ? eps : volScalarField(eps*0 + 1)
);

surfaceScalarField epsf("epsf", fvc::interpolate(eps));
surfaceScalarField alphaPhi("alphaPhi", epsf*phi);
// eps-weighted face flux of the previous step: the transient part of the face
// momentum balance (pEqn.H)
surfaceScalarField alphaPhi0("alphaPhi0", alphaPhi);

// The face flux uses the old time level explicitly as Euler does
{
    const word ddtName(mesh.ddtScheme("ddt(eps,U)")[0].wordToken());
    if (ddtName != "Euler")
    {
        FatalErrorInFunction
            << "ddtSchemes: 'ddt(eps,U)' is " << ddtName
            << "; demfoamSolver needs Euler (its face flux holds the old "
            << "time level as Euler does)" << exit(FatalError);
    }
}

// Hydrostatic part: p = p_rgh + rho*(g & x)
const volScalarField gh("gh", g & mesh.C());

volScalarField p
(
    IOobject("p", runTime.timeName(), mesh,
        IOobject::NO_READ, IOobject::AUTO_WRITE),
    p_rgh + rho*gh
);
// grad(p_rgh) that the cell momentum balance of the last step needed
// (pEqn.H); read back on a restart so that a continued run is bit-identical.
// Before the first step: the Gauss gradient.
volVectorField gradpRgh
(
    IOobject("gradp_rgh", runTime.timeName(), mesh,
        IOobject::READ_IF_PRESENT, IOobject::AUTO_WRITE),
    fvc::grad(p_rgh)
);
volVectorField gradp
(
    IOobject("gradp", runTime.timeName(), mesh,
        IOobject::NO_READ, IOobject::AUTO_WRITE),
    gradpRgh + rho*dimensionedVector(g)
);
volVectorField divTau
(
    IOobject("divTau", runTime.timeName(), mesh,
        IOobject::NO_READ, IOobject::AUTO_WRITE),
    rho*(fvc::laplacian(nu, U) + fvc::div(nu*dev2(T(fvc::grad(U)))))
);

label pRefCell = 0;
scalar pRefValue = 0.0;
setRefCell(p_rgh, pimple.dict(), pRefCell, pRefValue);
mesh.setFluxRequired(p_rgh.name());
