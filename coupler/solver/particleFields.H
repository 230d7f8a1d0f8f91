/*---------------------------------------------------------------------------*\
    demfoam: locally-averaged CFD-DEM solver (GPL-3.0-or-later)

Description
    Checks of the particle-side cell fields (received over a bridge or read
    from the start time): eps in (0, 1], Ksl >= 0, everything finite.  A bad
    value stops the run with the field name, the global cell and the value.

\*---------------------------------------------------------------------------*/

#ifndef particleFields_H
#define particleFields_H

#include "scalarField.H"
#include "vectorField.H"
#include <string>
#include "labelList.H"
#include "word.H"

namespace Foam
{

//- FatalError naming the first bad value; 'where' says where it came from
void checkParticleFields
(
    const scalarField& eps,
    const scalarField& Ksl,
    const vectorField& Us,
    const vectorField& f,
    const labelUList& globalCells,
    const std::string& where
);

} // End namespace Foam

#endif
