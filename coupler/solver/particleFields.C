/*---------------------------------------------------------------------------*\
    demfoam: locally-averaged CFD-DEM solver (GPL-3.0-or-later)
\*---------------------------------------------------------------------------*/

#include "particleFields.H"
#include "error.H"
#include "scalarField.H"
#include "vectorField.H"
#include <cmath>

namespace
{

bool finiteVec(const Foam::vector& v)
{
    return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

}


void Foam::checkParticleFields
(
    const scalarField& eps,
    const scalarField& Ksl,
    const vectorField& Us,
    const vectorField& f,
    const labelUList& globalCells,
    const std::string& where
)
{
    forAll(eps, i)
    {
        if (!(eps[i] > 0 && eps[i] <= 1))
        {
            FatalErrorInFunction
                << "field 'eps' (" << where.c_str() << ") = " << eps[i]
                << " in cell " << globalCells[i]
                << ": the fluid volume fraction must be in (0, 1]"
                << exit(FatalError);
        }
        if (!(Ksl[i] >= 0) || !std::isfinite(Ksl[i]))
        {
            FatalErrorInFunction
                << "field 'Ksl' (" << where.c_str() << ") = " << Ksl[i]
                << " kg/m^3/s in cell " << globalCells[i]
                << ": the exchange coefficient must be finite and >= 0"
                << exit(FatalError);
        }
        if (!finiteVec(Us[i]))
        {
            FatalErrorInFunction
                << "field 'Us' (" << where.c_str() << ") = " << Us[i]
                << " in cell " << globalCells[i] << ": must be finite"
                << exit(FatalError);
        }
        if (!finiteVec(f[i]))
        {
            FatalErrorInFunction
                << "field 'f' (" << where.c_str() << ") = " << f[i]
                << " in cell " << globalCells[i] << ": must be finite"
                << exit(FatalError);
        }
    }
}
